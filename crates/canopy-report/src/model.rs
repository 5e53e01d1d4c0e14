//! The report's content: every number the HTML, Markdown and JSON show, computed once.

use canopy_stats::Summary;
use serde::Serialize;

/// A whole report.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Provenance and counts.
    pub header: Header,
    /// Every failed run with its reason.
    pub failed_runs: Vec<FailedRun>,
    /// The scenario's requirements against these runs.
    pub requirements: Vec<RequirementResult>,
    /// Clearance per observed body pair.
    pub recontact: Vec<PairReport>,
    /// Loads per observed line.
    pub loads: Vec<LineReport>,
    /// Conditions at each deployment.
    pub deploys: Vec<DeployReport>,
    /// Touchdown per body.
    pub touchdown: Vec<TouchdownReport>,
    /// Which inputs drive each output.
    pub sensitivity: Vec<SensitivityReport>,
    /// How the headline statistics move as runs are added.
    pub convergence: Vec<ConvergenceReport>,
    /// Figures, in the order shown.
    pub figures: Vec<Figure>,
    /// A subset-simulation campaign's estimate (None for plain Monte Carlo).
    pub subset: Option<SubsetSection>,
    /// Guidance and staging decisions (None when the campaign records none).
    pub onboard: Option<OnboardReport>,
    /// Outputs the sensitivity analysis left out because they do not vary beyond numerical noise
    /// (a correlation of them would rank noise).
    pub constant_outputs: Vec<ConstantOutput>,
}

/// An output whose spread over the ok runs is numerical noise: reported as its value, never
/// correlated.
#[derive(Clone, Debug, Serialize)]
pub struct ConstantOutput {
    /// Column.
    pub column: String,
    /// Its value (the mean of the runs).
    pub value: f64,
    /// Unit.
    pub unit: String,
}

/// What the vehicle decided on board across the runs.
#[derive(Clone, Debug, Serialize)]
pub struct OnboardReport {
    /// Runs per number of bank reversals the entry guidance commanded (empty without it).
    pub reversals: Vec<ReversalCount>,
    /// Mean reversals per run.
    pub mean_reversals: Option<f64>,
    /// Separation height above ground the guidance chose, m.
    pub separation_altitude_m: Option<Stats>,
    /// Per event with a backup trigger: how often the backup fired it.
    pub backups: Vec<BackupReport>,
}

/// Runs that commanded a number of bank reversals.
#[derive(Clone, Debug, Serialize)]
pub struct ReversalCount {
    /// Reversals in a run.
    pub reversals: u32,
    /// Runs with that many.
    pub runs: usize,
}

/// How an event with a backup trigger fired.
#[derive(Clone, Debug, Serialize)]
pub struct BackupReport {
    /// Event name.
    pub event: String,
    /// Ok runs in which it fired.
    pub fired: usize,
    /// Of those, runs its backup trigger fired it in.
    pub fired_by_backup: usize,
}

/// Provenance and counts.
#[derive(Clone, Debug, Serialize)]
pub struct Header {
    /// Scenario name.
    pub scenario: String,
    /// Scenario file as the campaign named it.
    pub scenario_file: String,
    /// SHA-256 of the scenario text.
    pub scenario_sha256: String,
    /// SHA-256 of the scenario's input listing: the YAML and every table it loads.
    pub scenario_inputs_sha256: Option<String>,
    /// The scenario's input listing, one `<sha256>  <path>` line per file.
    pub scenario_inputs: Option<String>,
    /// Dispersion file, if any.
    pub dispersions_file: Option<String>,
    /// SHA-256 of the dispersion text.
    pub dispersions_sha256: Option<String>,
    /// Campaign seed.
    pub seed: Option<u64>,
    /// Runs the campaign has.
    pub campaign_runs: Option<u64>,
    /// Runs this report covers (rows read).
    pub runs_covered: u64,
    /// Whether some runs of the campaign are not covered.
    pub partial: bool,
    /// Part files read.
    pub parts: usize,
    /// canopy version that ran the campaign.
    pub campaign_canopy_version: Option<String>,
    /// Build identity that ran the campaign (`<version>+src.<source hash>`).
    pub campaign_build: Option<String>,
    /// canopy version that wrote the report.
    pub report_canopy_version: String,
    /// When the campaign finished (from its manifest), if known.
    pub campaign_finished_utc: Option<String>,
    /// When the report was written.
    pub generated_utc: String,
    /// Runs by status.
    pub counts: Counts,
    /// Campaign directory as given, used in replay commands.
    pub campaign_dir: String,
    /// Things the reader should know (missing scenario file, partial coverage).
    pub notes: Vec<String>,
    /// Whether the planet is flat: touchdown is then x/y in the plane, with no latitude and
    /// longitude.
    pub flat_planet: bool,
}

/// Runs by status.
#[derive(Clone, Debug, Serialize)]
pub struct Counts {
    /// Runs that completed.
    pub ok: u64,
    /// Runs that failed.
    pub failed: u64,
}

/// A failed run.
#[derive(Clone, Debug, Serialize)]
pub struct FailedRun {
    /// Run index.
    pub run_id: u64,
    /// Why it failed.
    pub reason: String,
    /// Command that reruns it alone.
    pub replay: String,
}

/// One run singled out (a worst case).
#[derive(Clone, Debug, Serialize)]
pub struct RunValue {
    /// Run index.
    pub run_id: u64,
    /// The value that singled it out.
    pub value: f64,
    /// Command that reruns it alone.
    pub replay: String,
}

/// Runs singled out in numbers, held as (run id, value) pairs and the replay command they
/// share: an envelope may list most of a 10^6-run campaign (985 000 runs of the synthesised
/// MSL one), where a replay string a run would be the largest thing the report holds.
/// Serialized exactly as a list of [`RunValue`].
#[derive(Clone, Debug, Default)]
pub struct Runs {
    /// (run id, value), in listed order.
    pub runs: Vec<(u64, f64)>,
    /// The replay command up to the run id (`canopy replay DIR --run `).
    pub replay_prefix: String,
}

impl Runs {
    /// Runs listed.
    pub fn len(&self) -> usize {
        self.runs.len()
    }

    /// Whether none is listed.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// Each run with its replay command, in listed order.
    pub fn iter(&self) -> impl Iterator<Item = RunValue> + '_ {
        self.runs.iter().map(|&(run_id, value)| RunValue {
            run_id,
            value,
            replay: format!("{}{run_id}", self.replay_prefix),
        })
    }
}

impl Serialize for Runs {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.iter())
    }
}

/// A column's statistics.
pub type Stats = Summary;

/// One requirement on one column, as `canopy check` judges it.
pub type RequirementResult = canopy_summary::Verdict;

/// Clearance of one body pair.
#[derive(Clone, Debug, Serialize)]
pub struct PairReport {
    /// First body.
    pub a: String,
    /// Second member: a body, or a line for a body-line pair.
    pub b: String,
    /// `body-body` or `body-line`.
    pub kind: String,
    /// Clearance column.
    pub column: String,
    /// Runs with a clearance value.
    pub n: u64,
    /// Runs with clearance below zero (recontact).
    pub recontacts: u64,
    /// recontacts / n.
    pub fraction: f64,
    /// Two-sided 95 % Clopper-Pearson interval on the recontact probability.
    pub ci95: [f64; 2],
    /// One-sided 95 % upper bound on the recontact probability.
    pub upper95: f64,
    /// The bound in words.
    pub statement: String,
    /// Minimum clearance, m.
    pub clearance_m: Stats,
    /// Time of closest approach, s.
    pub time_s: Stats,
    /// Speed of the closest points relative to each other at closest approach, m/s.
    pub relative_speed_mps: Stats,
    /// The same over the runs that recontact only (how hard the contacts were), m/s.
    pub contact_speed_mps: Stats,
    /// The runs with the smallest clearance.
    pub worst: Vec<RunValue>,
    /// For a pair that recontacts: the event the recontacts follow most often (the last event
    /// before the closest approach), in how many of them, and the median time after it, s.
    pub after_event: Option<AfterEvent>,
    /// Whether the clearance is the same in every run (its spread numerical noise): the depth is then
    /// set by the two shapes, not by the dispersions.
    pub constant_clearance: bool,
}

/// The event a pair's recontacts follow.
#[derive(Clone, Debug, Serialize)]
pub struct AfterEvent {
    /// Event name.
    pub event: String,
    /// Recontacting runs whose last event before the closest approach it is.
    pub runs: u64,
    /// Median time from the event to the closest approach, s.
    pub median_delay_s: f64,
}

/// Loads on one line.
#[derive(Clone, Debug, Serialize)]
pub struct LineReport {
    /// Line name.
    pub line: String,
    /// Snatch peak, N.
    pub snatch_n: Stats,
    /// Opening peak, N.
    pub opening_n: Stats,
    /// Overall peak, N.
    pub peak_n: Stats,
    /// Requirements on this line's columns.
    pub margins: Vec<RequirementResult>,
    /// Runs with the largest overall peak.
    pub worst: Vec<RunValue>,
}

/// Conditions at one deployment.
#[derive(Clone, Debug, Serialize)]
pub struct DeployReport {
    /// Deployed body.
    pub body: String,
    /// Mach.
    pub mach: Stats,
    /// Dynamic pressure, Pa.
    pub dynamic_pressure_pa: Stats,
    /// Altitude, m.
    pub altitude_m: Stats,
    /// Time, s.
    pub time_s: Stats,
    /// The qualification box and the runs outside it.
    pub envelope: Option<EnvelopeReport>,
}

/// A deployment box and how the runs sit in it.
#[derive(Clone, Debug, Serialize)]
pub struct EnvelopeReport {
    /// Label.
    pub label: String,
    /// Mach range.
    pub mach: [f64; 2],
    /// Dynamic pressure range, Pa.
    pub dynamic_pressure_pa: [f64; 2],
    /// Runs inside.
    pub inside: u64,
    /// Runs outside, with their Mach as value.
    pub outside: Runs,
    /// One-sided 95 % upper bound on the probability of deploying outside.
    pub outside_upper95: f64,
    /// Each side of the box some run crossed: how many runs and by how much.
    pub sides: Vec<EnvelopeSide>,
}

/// Runs beyond one side of a deployment box.
#[derive(Clone, Debug, Serialize)]
pub struct EnvelopeSide {
    /// `Mach above`, `Mach below`, `q above`, `q below`.
    pub side: String,
    /// The bound crossed (Mach, or Pa).
    pub bound: f64,
    /// Runs beyond it.
    pub runs: u64,
    /// Largest excess beyond it (Mach, or Pa).
    pub max_excess: f64,
    /// Median excess of those runs.
    pub median_excess: f64,
}

/// A covariance ellipse and how much of the sample it holds.
#[derive(Clone, Debug, Serialize)]
pub struct EllipseReport {
    /// `1-sigma`, `2-sigma`, `3-sigma`, `99 %`.
    pub label: String,
    /// Mahalanobis radius.
    pub k: f64,
    /// Probability a bivariate normal puts inside.
    pub probability: f64,
    /// Semi-major axis (unit of the frame).
    pub semi_major: f64,
    /// Semi-minor axis.
    pub semi_minor: f64,
    /// Major-axis angle from the first axis towards the second, deg.
    pub angle_deg: f64,
    /// Fraction of the runs inside.
    pub contained: f64,
}

/// Touchdown of one body.
#[derive(Clone, Debug, Serialize)]
pub struct TouchdownReport {
    /// Body.
    pub body: String,
    /// Runs in which it touched down.
    pub n: usize,
    /// Impact speed, m/s.
    pub speed_mps: Stats,
    /// Downrange, m.
    pub downrange_m: Stats,
    /// Crossrange, m.
    pub crossrange_m: Stats,
    /// Latitude, deg.
    pub latitude_deg: Stats,
    /// Longitude, deg.
    pub longitude_deg: Stats,
    /// Ellipses in the downrange/crossrange plane (m), about the mean.
    pub ellipses_m: Vec<EllipseReport>,
    /// Ellipses in the longitude/latitude plane (deg), about the mean.
    pub ellipses_deg: Vec<EllipseReport>,
    /// The target against this body's points (primary body only).
    pub target: Option<TargetReport>,
    /// Why there are no ellipses, when there are none.
    pub no_ellipse: Option<String>,
}

/// The radii the touchdowns are counted within, m.
pub const MISS_RADII_M: [f64; 4] = [1_000.0, 5_000.0, 10_000.0, 25_000.0];

/// Touchdowns within a radius of the target.
#[derive(Clone, Debug, Serialize)]
pub struct MissCount {
    /// Radius, m.
    pub radius_m: f64,
    /// Runs that touched down within it.
    pub runs: usize,
    /// Runs with a touchdown.
    pub of: usize,
}

/// Touchdown points against the target.
#[derive(Clone, Debug, Serialize)]
pub struct TargetReport {
    /// Target latitude, deg.
    pub latitude_deg: f64,
    /// Target longitude, deg.
    pub longitude_deg: f64,
    /// Target downrange, m.
    pub downrange_m: f64,
    /// Target crossrange, m.
    pub crossrange_m: f64,
    /// Distance from the mean touchdown to the target, m.
    pub mean_miss_m: f64,
    /// Median distance of the touchdowns from the target, m.
    pub median_miss_m: f64,
    /// 90th percentile distance from the target, m.
    pub p90_miss_m: f64,
    /// 99th percentile distance from the target, m.
    pub p99_miss_m: f64,
    /// Touchdowns within each of [`MISS_RADII_M`] of the target.
    pub within: Vec<MissCount>,
    /// Whether the target lies inside the 99 % ellipse (None: the points have no ellipse).
    pub inside_99: Option<bool>,
}

/// Rank correlations of one output with every input.
#[derive(Clone, Debug, Serialize)]
pub struct SensitivityReport {
    /// Output column.
    pub output: String,
    /// Runs used.
    pub n: usize,
    /// |rho| above which a correlation is significant at about 95 %.
    pub threshold: f64,
    /// (input column, Spearman rho), by decreasing |rho|.
    pub ranking: Vec<(String, f64)>,
}

/// One statistic as the campaign grows.
#[derive(Clone, Debug, Serialize)]
pub struct ConvergenceReport {
    /// What it is.
    pub quantity: String,
    /// Column.
    pub column: String,
    /// Unit.
    pub unit: String,
    /// Run counts (the first N runs covered, by run id).
    pub n: Vec<u64>,
    /// The statistic at each N.
    pub value: Vec<f64>,
    /// 95 % lower bound at each N (order statistics, or Clopper-Pearson; NaN: unbounded).
    pub lower: Vec<f64>,
    /// 95 % upper bound at each N (NaN: too few runs to bound it).
    pub upper: Vec<f64>,
    /// Runs needed before the upper bound exists (percentiles), if more than N.
    pub runs_to_bound: Option<u64>,
}

impl ConvergenceReport {
    /// An empty series for `quantity` of `column`.
    pub fn new(quantity: String, unit: String, column: String) -> Self {
        ConvergenceReport {
            quantity,
            column,
            unit,
            n: Vec::new(),
            value: Vec::new(),
            lower: Vec::new(),
            upper: Vec::new(),
            runs_to_bound: None,
        }
    }
}

/// A figure file pair.
#[derive(Clone, Debug, Serialize)]
pub struct Figure {
    /// File stem under `figures/` (`.png` and `.svg`).
    pub stem: String,
    /// Section it belongs to.
    pub section: String,
    /// Caption.
    pub caption: String,
}

/// A subset-simulation campaign's estimate as its manifest records it (the report's input).
#[derive(Clone, Debug, Default, Serialize)]
pub struct SubsetEstimate {
    /// The failure condition.
    pub failure: String,
    /// Level probability.
    pub p0: f64,
    /// Runs per level.
    pub samples_per_level: u64,
    /// How chains moved (`conditional rho 0.8`, `modified Metropolis spread 1`).
    pub sampler: String,
    /// Estimated failure probability.
    pub probability: f64,
    /// Its c.o.v. (levels uncorrelated, Au & Beck).
    pub cov: f64,
    /// The c.o.v. bound for fully correlated levels.
    pub cov_upper: f64,
    /// Runs used.
    pub runs: u64,
    /// Whether the last level reached the failure domain.
    pub converged: bool,
    /// Probability of the last level's domain (an upper bound when not converged).
    pub bound: f64,
    /// Plain Monte Carlo runs for the same c.o.v.
    pub plain_runs_same_cov: f64,
    /// The levels.
    pub levels: Vec<SubsetLevel>,
}

/// One level of a subset simulation.
#[derive(Clone, Debug, Default, Serialize)]
pub struct SubsetLevel {
    /// Level index.
    pub level: u64,
    /// The threshold its runs were conditioned on (NaN at level 0: none).
    pub threshold_in: f64,
    /// The threshold it chose (0 at the last level: failure).
    pub threshold_next: f64,
    /// P(F_{i+1} | F_i).
    pub conditional_probability: f64,
    /// Chain correlation factor.
    pub gamma: f64,
    /// c.o.v. of this level's probability.
    pub cov: f64,
    /// Runs made.
    pub runs: u64,
    /// Fraction of chain moves accepted.
    pub acceptance: f64,
    /// Failed states at this level.
    pub failures: u64,
}

/// The subset section of a report.
#[derive(Clone, Debug, Serialize)]
pub struct SubsetSection {
    /// The estimate.
    pub estimate: SubsetEstimate,
    /// Level 0 alone is a plain Monte Carlo sample: its failures, runs and 95 % Clopper-Pearson
    /// interval, for the comparison.
    pub level0_failures: u64,
    /// Level-0 runs.
    pub level0_runs: u64,
    /// Two-sided 95 % Clopper-Pearson interval of the level-0 fraction.
    pub level0_interval_95: (f64, f64),
    /// Runs whose response is > 0 (failures), largest response first (every level).
    pub failed: Vec<RunValue>,
    /// How many runs failed in all.
    pub failed_total: u64,
    /// One sentence.
    pub statement: String,
}
