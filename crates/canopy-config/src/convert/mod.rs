//! Raw scenario structs into a validated [`Scenario`], in one place: names resolved to ids,
//! degrees to radians, tables built and checked, CSV files read, initial states turned into
//! inertial states, and the simulator's own validation run with its errors located in the file.

use crate::ConfigError;
use crate::csv::CsvTable;
use crate::index::PathIndex;
use crate::raw::*;
use canopy_sim::aero::{AddedMass, AeroModel, FillTime, Inflation, ParachuteAero, RigidAero};
use canopy_sim::atmosphere::{Atmosphere, AtmosphereModel, AtmosphereTable, WindProfile};
use canopy_sim::control::wind_attitude;
use canopy_sim::line::TensionLaw;
use canopy_sim::planet::{Ellipsoid, Geodetic, Planet, PlanetShape};
use canopy_sim::table::{Table1, Table2, TableError};
use canopy_sim::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

mod aero;
mod environment;
mod guidance;
mod initial;
mod recontact;
mod report;
mod scenario;

use aero::aero;
pub use canopy_contract::{DeployEnvelope, ReportSettings, Target};
use environment::{atmosphere, planet};
use initial::{controller, initial_state};
use report::report_settings;
use scenario::convert;

/// A scenario read from a file, with what the campaign layer needs besides the simulation.
#[derive(Debug, Clone)]
pub struct LoadedScenario {
    /// The validated scenario.
    pub scenario: Scenario,
    /// Free-text description from the file.
    pub description: Option<String>,
    /// The file's `requirements` block, untouched (read by the campaign checker).
    pub requirements: Option<serde_yaml::Value>,
    /// What the campaign report draws besides the data.
    pub report: ReportSettings,
    /// The file it came from.
    pub file: PathBuf,
    /// Its text, for hashing and provenance.
    pub text: String,
    /// Every file the scenario was built from, as (path as named, SHA-256): the scenario file
    /// first by its file name, then each table it loads by the path the scenario gives it
    /// (relative to the scenario's folder), sorted.
    pub inputs: Vec<(String, String)>,
}

impl LoadedScenario {
    /// The input closure as a `sha256sum`-style listing, one line per file
    /// ([`canopy_contract::input_listing`]).
    pub fn inputs_listing(&self) -> String {
        canopy_contract::input_listing(&self.inputs)
    }

    /// SHA-256 of [`Self::inputs_listing`]: changes when the scenario file or any table it
    /// loads changes.
    pub fn inputs_sha256(&self) -> String {
        canopy_contract::sha256_hex(self.inputs_listing())
    }
}

struct Ctx<'a> {
    file: &'a Path,
    dir: PathBuf,
    index: &'a PathIndex,
    csv: &'a CsvCache,
}

/// CSV tables already read, by file name as written in the scenario (so dispersed variants
/// of one scenario read each table once), and where to read a table named so instead of
/// beside the scenario (a campaign's stored copy of its inputs).
#[derive(Debug, Default)]
struct CsvCache(Mutex<HashMap<String, CsvEntry>>, HashMap<String, PathBuf>);

/// One CSV table as read (or why it could not be), with the path it was read from.
type CsvEntry = Result<(PathBuf, CsvTable), ConfigError>;

/// What every conversion step returns: the value, or where in the file it went wrong.
pub type ConfigResult<T> = Result<T, ConfigError>;

impl Ctx<'_> {
    fn err(&self, path: &str, message: impl Into<String>) -> ConfigError {
        let (line, column) = self.index.locate(path).unwrap_or((1, 1));
        ConfigError {
            file: self.file.to_path_buf(),
            line,
            column,
            path: path.to_string(),
            message: message.into(),
        }
    }

    fn finite(&self, path: &str, v: f64) -> ConfigResult<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(path, format!("must be a finite number, got {v}")))
        }
    }

    fn pos(&self, path: &str, v: f64) -> ConfigResult<f64> {
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(path, format!("must be > 0, got {v}")))
        }
    }

    fn vec(&self, path: &str, v: [f64; 3]) -> ConfigResult<Vec3> {
        for (i, x) in v.iter().enumerate() {
            self.finite(&format!("{path}[{i}]"), *x)?;
        }
        Ok(Vec3::from(v))
    }

    fn table1(
        &self,
        path: &str,
        s: &RawSeries,
        x_scale: f64,
        y_scale: f64,
    ) -> ConfigResult<Table1> {
        let x = s.x.iter().map(|v| v * x_scale).collect();
        let y = s.y.iter().map(|v| v * y_scale).collect();
        Table1::new(x, y).map_err(|e| self.table_err(path, e))
    }

    fn table_err(&self, path: &str, e: TableError) -> ConfigError {
        self.err(path, e.to_string())
    }

    /// The scenario file (its text's SHA-256 given) and the tables read so far, as (path as
    /// named, SHA-256), the tables sorted by path.
    fn inputs(&self, file: &Path, text_sha256: &str) -> Vec<(String, String)> {
        let name = file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let cache = self.csv.0.lock().unwrap_or_else(|p| p.into_inner());
        let mut tables: Vec<(String, String)> = cache
            .iter()
            .filter_map(|(n, e)| e.as_ref().ok().map(|(_, t)| (n.clone(), t.sha256.clone())))
            .collect();
        tables.sort();
        std::iter::once((name, text_sha256.to_string()))
            .chain(tables)
            .collect()
    }

    fn csv_path(&self, name: &str) -> PathBuf {
        match self.csv.1.get(name) {
            Some(p) => p.clone(),
            None => self.dir.join(name),
        }
    }

    /// Reads a CSV table named at `field`; a file that cannot be read at all is reported at the
    /// field that names it, problems inside it at their own line and column.
    fn read_csv(&self, field: &str, name: &str) -> ConfigResult<(PathBuf, CsvTable)> {
        let mut cache = self.csv.0.lock().unwrap_or_else(|p| p.into_inner());
        let entry = cache.entry(name.to_string()).or_insert_with(|| {
            let path = self.csv_path(name);
            match CsvTable::read(&path) {
                Ok(t) => Ok((path, t)),
                Err(e) if e.line == 0 => {
                    Err(self.err(field, format!("{} ({})", e.message, path.display())))
                }
                Err(e) => Err(e),
            }
        });
        entry.clone()
    }
}

fn lookup<T>(list: &[(String, T)], name: &str) -> Option<usize> {
    list.iter().position(|(n, _)| n == name)
}

/// A scenario file read once: its text, its YAML document and the tables it names. Dispersed
/// variants are built from modified copies of `document` without touching the disk again.
#[derive(Debug)]
pub struct ScenarioSource {
    /// The file, as named.
    pub file: PathBuf,
    /// Its text.
    pub text: String,
    /// Its YAML document.
    pub document: serde_yaml::Value,
    /// SHA-256 of `text`, hashed once rather than for every dispersed variant.
    text_sha256: String,
    index: PathIndex,
    csv: CsvCache,
    base: LoadedScenario,
    /// The guidance table built from the nominal scenario, shared by every dispersed variant.
    reference: Option<std::sync::Arc<EtpcTable>>,
}

impl ScenarioSource {
    /// Parses and validates scenario text; `file` names it in errors and locates its CSV tables.
    pub fn new(text: &str, file: &Path) -> ConfigResult<Self> {
        Self::with_tables(text, file, HashMap::new())
    }

    /// [`Self::new`], reading each table the scenario names as a key of `tables` from the path
    /// it maps to (a campaign's stored copy) rather than from beside `file`; the input listing
    /// still names each table as the scenario writes it, so its hashes are the original's.
    pub fn with_tables(
        text: &str,
        file: &Path,
        tables: HashMap<String, PathBuf>,
    ) -> ConfigResult<Self> {
        let index = PathIndex::build(text).map_err(|e| crate::syntax_error(file, e))?;
        let csv = CsvCache(Mutex::default(), tables);
        let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
        let ctx = Ctx {
            file,
            dir,
            index: &index,
            csv: &csv,
        };
        if index.is_empty() {
            return Err(ctx.err(
                "",
                "the file is empty; a scenario needs name, planet, atmosphere, parts and bodies",
            ));
        }
        let serde_err = |e| crate::yaml_error_indexed(file, e, &index);
        let raw: RawScenario = serde_yaml::from_str(text).map_err(serde_err)?;
        let document: serde_yaml::Value = serde_yaml::from_str(text).map_err(serde_err)?;
        let text_sha256 = canopy_contract::sha256_hex(text);
        let mut base = finish(&ctx, &raw, file, text, &text_sha256)?;
        let reference = match &base.scenario.guidance {
            Some(_) => Some(std::sync::Arc::new(
                build_reference(&base.scenario).map_err(|e| {
                    ctx.err(
                        "guidance",
                        format!("building the reference from the nominal run: {e}"),
                    )
                })?,
            )),
            None => None,
        };
        attach(&mut base.scenario, &reference);
        Ok(ScenarioSource {
            reference,
            file: file.to_path_buf(),
            text: text.to_string(),
            document,
            text_sha256,
            index,
            csv,
            base,
        })
    }

    /// The scenario as written.
    pub fn base(&self) -> &LoadedScenario {
        &self.base
    }

    /// The same scenario file with its document replaced by `document` (the file's document
    /// with command-line overrides applied): the nominal, its guidance reference and the tables
    /// it reads are rebuilt from it, and every dispersed variant is built from it. The file, its
    /// text and its hash stay those of the file; errors are located in the file at the field.
    pub fn overridden(&self, document: serde_yaml::Value) -> ConfigResult<Self> {
        // the tables are read from where this source reads them (a campaign's stored copy)
        let csv = CsvCache(Mutex::default(), self.csv.1.clone());
        let ctx = Ctx {
            file: &self.file,
            dir: self.file.parent().map(Path::to_path_buf).unwrap_or_default(),
            index: &self.index,
            csv: &csv,
        };
        let raw: RawScenario =
            serde_yaml::from_value(document.clone()).map_err(|e| ctx.err("", e.to_string()))?;
        let mut base = finish(&ctx, &raw, &self.file, &self.text, &self.text_sha256)?;
        let reference = match &base.scenario.guidance {
            Some(_) => Some(std::sync::Arc::new(build_reference(&base.scenario).map_err(
                |e| ctx.err("guidance", format!("building the reference from the nominal run: {e}")),
            )?)),
            None => None,
        };
        attach(&mut base.scenario, &reference);
        Ok(ScenarioSource {
            reference,
            file: self.file.clone(),
            text: self.text.clone(),
            document,
            text_sha256: self.text_sha256.clone(),
            index: self.index.clone(),
            csv,
            base,
        })
    }

    /// Line and column of `path` in the file, or of its longest prefix that is in it.
    pub fn locate(&self, path: &str) -> Option<(usize, usize)> {
        self.index.locate(path)
    }

    /// Every table the scenario loaded: (name as the scenario writes it, the file read,
    /// SHA-256 of its text), sorted by name.
    pub fn table_files(&self) -> Vec<(String, PathBuf, String)> {
        let cache = self.csv.0.lock().unwrap_or_else(|p| p.into_inner());
        let mut out: Vec<(String, PathBuf, String)> = cache
            .iter()
            .filter_map(|(n, e)| {
                e.as_ref()
                    .ok()
                    .map(|(p, t)| (n.clone(), p.clone(), t.sha256.clone()))
            })
            .collect();
        out.sort();
        out
    }

    /// Builds and validates the scenario from a modified copy of [`Self::document`]; errors name
    /// the field and where it sits in the original file.
    pub fn build(&self, document: &serde_yaml::Value) -> ConfigResult<LoadedScenario> {
        self.build_owned(document.clone())
    }

    /// [`Self::build`] from a document the caller gives up (a campaign's dispersed copy), so
    /// that it is not copied again.
    pub fn build_owned(&self, document: serde_yaml::Value) -> ConfigResult<LoadedScenario> {
        let dir = self
            .file
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let ctx = Ctx {
            file: &self.file,
            dir,
            index: &self.index,
            csv: &self.csv,
        };
        // deserialised from the document in place, so that an error can be located in it
        let raw = {
            use serde::Deserialize;
            RawScenario::deserialize(&document).map_err(|e| {
                let message = crate::with_suggestion(&e.to_string());
                let path = crate::unknown_key_path(&document, &message)
                    .unwrap_or_else(|| "(the dispersed document)".into());
                ctx.err(&path, message)
            })?
        };
        let mut out = finish(&ctx, &raw, &self.file, &self.text, &self.text_sha256)?;
        attach(&mut out.scenario, &self.reference);
        Ok(out)
    }
}

/// Gives a scenario's guidance the table built from the nominal (a dispersed variant never
/// builds its own: the guidance knows only the nominal).
fn attach(scenario: &mut Scenario, reference: &Option<std::sync::Arc<EtpcTable>>) {
    if let Some(g) = scenario.guidance.as_mut() {
        g.table = reference.clone();
    }
}

fn finish(
    ctx: &Ctx,
    raw: &RawScenario,
    file: &Path,
    text: &str,
    text_sha256: &str,
) -> ConfigResult<LoadedScenario> {
    let scenario = convert(ctx, raw)?;
    scenario
        .validate()
        .map_err(|e| ctx.err(&e.path, e.message))?;
    let report = report_settings(ctx, raw, &scenario)?;
    Ok(LoadedScenario {
        scenario,
        description: raw.description.clone(),
        requirements: raw.requirements.clone(),
        report,
        file: file.to_path_buf(),
        text: text.to_string(),
        inputs: ctx.inputs(file, text_sha256),
    })
}

/// Parses scenario text; `file` names it in errors and locates its CSV tables.
pub fn parse_scenario(text: &str, file: &Path) -> ConfigResult<LoadedScenario> {
    Ok(ScenarioSource::new(text, file)?.base)
}
