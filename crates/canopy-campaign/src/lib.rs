//! canopy-campaign: dispersed Monte Carlo campaigns.
//!
//! A campaign is (scenario, dispersion file, seed, N). Run `i` applies the dispersions drawn for
//! (seed, i) to the scenario document, builds and validates it, simulates it and becomes one
//! summary row; a run that fails (invalid dispersed scenario, numerical failure, panic) becomes
//! a `failed` row with its reason, and the campaign goes on. Runs fall into fixed batches
//! (`batch_size` runs each, whatever the thread count); the workers of a rayon pool take runs in
//! order from one counter, and each batch becomes one Parquet part file
//! `summary/part-NNNNNN.parquet`, rows in run order, written to a temporary name and renamed as
//! soon as its last run is in, while the workers go on. So memory stays bounded (about one
//! batch per worker in flight), a reader never sees a torn file, and the content is identical
//! for any number of threads.
//!
//! Every part file and the [`manifest`] record the build (version and source hash, [`Build`])
//! and the scenario's whole input closure (the YAML and every table it loads) besides the
//! dispersions, seed and size; resume and [`merge`] refuse any difference, naming it. The
//! summary-table contract that readers share (columns, provenance keys, part-file reading,
//! requirement checks) is canopy-summary.

mod identity;
pub mod manifest;
mod merge;
mod output;
pub mod provenance;
mod run;
mod schema;
pub mod stored;
mod subset;
pub mod time;

use canopy_config::ScenarioSource;
use canopy_dispersion::DispersionFile;
use canopy_parquet::TypedColumn;
use canopy_sim::{RunOutput, Scenario, Simulation};
use std::path::PathBuf;
use thiserror::Error;

pub use canopy_summary::provenance::SCHEMA_VERSION;
pub use identity::Build;
pub use manifest::Manifest;
pub use merge::{MergeReport, merge};
pub use schema::{ColumnKind, ColumnSpec};
pub use stored::{StoredInputs, read_stored};
pub use subset::SubsetRun;

/// A campaign could not be run or written.
#[derive(Debug, Error)]
pub enum CampaignError {
    /// The output could not be written.
    #[error("{0}")]
    Write(#[from] canopy_parquet::FileError),
    /// Other I/O.
    #[error("{path}: {message}")]
    Io {
        /// File or folder.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// Bad settings, or a directory that holds another campaign.
    #[error("{0}")]
    Settings(String),
    /// The part files could not be read as one campaign.
    #[error("{0}")]
    Summary(#[from] canopy_summary::SummaryError),
    /// Every run of the first batch failed for the same input reason (an invalid dispersed
    /// scenario, a dispersion that cannot be applied): the campaign stopped there rather than
    /// fail every run. The batch's part file, with every reason, is written.
    #[error(
        "every run of the first batch (runs {first}-{last}) failed for the same reason, so the campaign stopped rather than fail every run; run {first}: {reason}"
    )]
    AllFailed {
        /// The batch's first run.
        first: u64,
        /// Its last run.
        last: u64,
        /// Run `first`'s reason.
        reason: String,
    },
}

/// Whether a failed run's reason is in its inputs (the dispersed scenario, the dispersions),
/// not in the flight: such a reason repeats for every draw.
pub fn is_input_reason(reason: &str) -> bool {
    reason.starts_with("invalid dispersed scenario") || reason.starts_with("dispersion:")
}

/// The reason every record failed for, when all failed for one input reason (numbers in the
/// reasons aside: a drawn value differs from run to run).
pub fn uniform_input_reason(records: &[RunRecord]) -> Option<String> {
    // each number (digits, sign, point, exponent) as one `#`
    let shape = |r: &str| -> String {
        let mut out = String::with_capacity(r.len());
        let mut in_number = false;
        for c in r.chars() {
            let numeric = c.is_ascii_digit() || (in_number && matches!(c, '.' | 'e' | '-' | '+'));
            if numeric && !in_number {
                out.push('#');
            } else if !numeric {
                out.push(c);
            }
            in_number = numeric;
        }
        out
    };
    let first = records.first()?.result.as_ref().err()?;
    if !is_input_reason(first) {
        return None;
    }
    let want = shape(first);
    records
        .iter()
        .all(|r| r.result.as_ref().err().is_some_and(|e| shape(e) == want))
        .then(|| first.clone())
}

/// One run's record: what was applied and what came of it.
#[derive(Clone, Debug)]
pub struct RunRecord {
    /// Run index.
    pub run_id: u64,
    /// Applied dispersion values, in the campaign's input order (NaN if they could not be drawn).
    pub inputs: Vec<f64>,
    /// The run's outcome, or why it failed.
    pub result: Result<RunOutput, String>,
}

/// Campaign settings.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Campaign seed.
    pub seed: u64,
    /// Number of runs.
    pub runs: u64,
    /// Runs per part file.
    pub batch_size: u64,
    /// Worker threads (None: rayon's default, one per core).
    pub threads: Option<usize>,
    /// Run only shard `I` of `N` (batches `b` with `b % N == I`), for several machines sharing one
    /// campaign directory.
    pub shard: Option<(u64, u64)>,
}

/// Progress reported after each batch.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Runs done.
    pub done: u64,
    /// Runs in the campaign.
    pub total: u64,
    /// Failed so far.
    pub failed: u64,
    /// Seconds since the start.
    pub elapsed_s: f64,
    /// Of `done`, the runs kept from part files already in the directory (a resumed or
    /// finished campaign), which took no time now.
    pub kept: u64,
}

/// A scenario with its dispersions, ready to run any run index.
pub struct Campaign<'a> {
    source: &'a ScenarioSource,
    dispersions: Option<&'a DispersionFile>,
    inputs: Vec<String>,
    columns: Vec<ColumnSpec>,
    panic_at: Option<u64>,
    max_run_wall_s: Option<f64>,
    overrides: Vec<String>,
    output: output::Output,
    build: Build,
}

impl<'a> Campaign<'a> {
    /// Sets up a campaign; the summary columns follow from the scenario's lines, observed
    /// chutes and pairs, bodies and events, and the dispersion file's inputs; `build` is the
    /// build that runs it, recorded in every part file and the manifest.
    pub fn new(
        source: &'a ScenarioSource,
        dispersions: Option<&'a DispersionFile>,
        build: Build,
    ) -> Self {
        let inputs = dispersions.map(|d| d.input_names()).unwrap_or_default();
        let units: Vec<(String, &'static str)> = dispersions
            .map(|d| {
                d.input_sources()
                    .iter()
                    .zip(&inputs)
                    .map(|((path, apply), name)| {
                        (
                            name.clone(),
                            schema::input_unit(&source.document, path, apply),
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        let target = source
            .base()
            .report
            .target
            .as_ref()
            .filter(|t| t.downrange_m.is_finite())
            .map(|t| (t.downrange_m, t.crossrange_m));
        let columns = schema::columns(&source.base().scenario, &units, target);
        Campaign {
            source,
            dispersions,
            inputs,
            columns,
            panic_at: None,
            max_run_wall_s: None,
            overrides: Vec::new(),
            output: output::Output::default(),
            build,
        }
    }

    /// Fault injection for tests: run `index` panics inside the simulation step.
    pub fn inject_panic_at(&mut self, index: u64) {
        self.panic_at = Some(index);
    }

    /// Fault injection for tests: the output directory behaves as a file system with room for
    /// `bytes` bytes of files (those already in it count); a write past that fails as a full
    /// disk does (`No space left on device`), after writing what fits.
    pub fn limit_output_bytes(&mut self, bytes: Option<u64>) {
        self.output = output::Output { capacity: bytes };
    }

    /// Caps every run's wall-clock time (`canopy run --max-run-wall-s`); a run over it becomes a
    /// failed row naming the limit and the simulated time reached. Recorded in the manifest, and
    /// replay reruns under the same limit. The scenario's `limits.max_wall_s` applies as well.
    pub fn set_max_run_wall_s(&mut self, limit_s: Option<f64>) -> Result<(), CampaignError> {
        if let Some(w) = limit_s
            && !(w > 0.0 && w.is_finite())
        {
            return Err(CampaignError::Settings(format!(
                "the wall-clock limit per run must be > 0 s, got {w}"
            )));
        }
        self.max_run_wall_s = limit_s;
        Ok(())
    }

    /// Records the overrides the scenario and the dispersion file were given
    /// ([`canopy_dispersion::apply_overrides`], which the caller applies to both before
    /// [`Campaign::new`]) in every part file and the manifest: part of the campaign's identity.
    pub fn set_overrides(&mut self, overrides: &[canopy_dispersion::Override]) {
        self.overrides = canopy_dispersion::overrides::records(overrides);
    }

    /// The summary columns, in file order.
    pub fn columns(&self) -> &[ColumnSpec] {
        &self.columns
    }

    /// The dispersed scenario of run `index` and the values applied.
    pub fn scenario_for(&self, seed: u64, index: u64) -> (Vec<f64>, Result<Scenario, String>) {
        self.dispersed(|d, doc| d.apply(seed, index, doc))
    }

    /// The scenario with the dispersions `apply` writes into a copy of the document, and the
    /// values applied (the base scenario when the campaign disperses nothing).
    fn dispersed(
        &self,
        apply: impl FnOnce(
            &DispersionFile,
            &mut serde_yaml::Value,
        ) -> Result<Vec<(String, f64)>, String>,
    ) -> (Vec<f64>, Result<Scenario, String>) {
        let Some(d) = self.dispersions else {
            return (Vec::new(), Ok(self.source.base().scenario.clone()));
        };
        let mut doc = self.source.document.clone();
        match apply(d, &mut doc) {
            Err(e) => (
                vec![f64::NAN; self.inputs.len()],
                Err(format!("dispersion: {e}")),
            ),
            Ok(applied) => {
                let values = applied.iter().map(|(_, v)| *v).collect();
                let built = self
                    .source
                    .build_owned(doc)
                    .map(|l| l.scenario)
                    .map_err(|e| format!("invalid dispersed scenario: {}: {}", e.path, e.message));
                (values, built)
            }
        }
    }

    /// Runs one index, catching panics; `history_hz` records a time history as well.
    pub fn run_one(&self, seed: u64, index: u64, history_hz: Option<f64>) -> RunRecord {
        let (inputs, scenario) = self.scenario_for(seed, index);
        self.execute(index, inputs, scenario, history_hz)
    }

    /// The dispersed scenario at standard-normal coordinates `u` (one per input, see
    /// `DispersionFile::values_from_normal`) and the values applied.
    pub fn scenario_at_normal(&self, u: &[f64]) -> (Vec<f64>, Result<Scenario, String>) {
        self.dispersed(|d, doc| d.apply_normal(u, doc))
    }

    /// Runs the point `u` of the standard-normal space as run `index`, catching panics.
    pub fn run_normal(&self, u: &[f64], index: u64, history_hz: Option<f64>) -> RunRecord {
        let (inputs, scenario) = self.scenario_at_normal(u);
        self.execute(index, inputs, scenario, history_hz)
    }

    fn execute(
        &self,
        index: u64,
        inputs: Vec<f64>,
        scenario: Result<Scenario, String>,
        history_hz: Option<f64>,
    ) -> RunRecord {
        let result = scenario.and_then(|sc| {
            let inject = self.panic_at == Some(index);
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let mut sim = Simulation::new(sc).map_err(|e| e.to_string())?;
                if let Some(w) = self.max_run_wall_s {
                    sim.set_wall_limit(w);
                }
                if let Some(hz) = history_hz {
                    sim.record_history(hz);
                }
                if inject {
                    panic!("injected fault in run {index}");
                }
                sim.run().map_err(|e| e.to_string())
            }))
            .unwrap_or_else(|p| {
                let msg = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                Err(format!("panic: {msg}"))
            })
        });
        RunRecord {
            run_id: index,
            inputs,
            result,
        }
    }

    /// Summary table of some records (one row each, in the given order).
    pub fn table(&self, records: &[RunRecord]) -> Vec<TypedColumn> {
        schema::table(&self.columns, self.inputs.len(), records)
    }
}
