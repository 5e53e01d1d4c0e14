//! canopy-dispersion: the Monte Carlo dispersion sampler.
//!
//! A dispersion file (`dispersions/*.yaml`) names a scenario and a list of parameters, each a
//! dotted path into the scenario YAML, a distribution, how the draw is applied and optional
//! clipping bounds:
//!
//! ```yaml
//! scenario: ../scenarios/mars-smart-lander.yaml     # relative to this file
//! parameters:
//!   - path: lines.supersonic_riser.stiffness_n_per_m  # `[i]` indexes sequences: atmosphere.wind.east_mps[0]
//!     apply: scale                                     # absolute | delta | scale
//!     distribution: {type: normal, mean: 1.0, sigma: 0.05}
//!     bounds: [0.8, 1.2]                               # optional: draws are clipped to these
//!   - path: [bodies.lander.initial.entry.speed_mps, bodies.lander.initial.entry.flight_path_deg]
//!     apply: delta
//!     distribution: {type: multivariate_normal, mean: [0.0, 0.0], covariance: [[4.0, 0.01], [0.01, 0.0025]]}
//!   - path: atmosphere.density_perturbation
//!     distribution: {type: altitude_profile, altitude_m: [0, 10000], sigma: [0.02, 0.023], correlation_length_m: 8000}
//! ```
//!
//! # Distributions
//!
//! `normal{mean, sigma}`; `truncated_normal{mean, sigma, min, max}` (exact truncation by
//! rejection, not clipping; the bounds must bracket the mean); `uniform{min, max}`;
//! `lognormal{mu, sigma}` (of the underlying normal); `triangular{min, mode, max}`;
//! `choice{values, weights}` (weights optional, equal by default); `multivariate_normal{mean,
//! covariance}` (the path is a list as long as `mean`); `altitude_profile{altitude_m, sigma,
//! correlation_length_m, sigma_scale = 1}`.
//!
//! The multivariate normal is `mean + L z` with `L L^T = covariance` from a Cholesky
//! factorisation that accepts positive *semi*-definite matrices: a pivot within 1e-12 of the
//! largest variance counts as zero (its column of `L` is zero, and the rest of that column of the
//! Schur complement must vanish too); a symmetric matrix that is not PSD, or an asymmetric one,
//! is refused at load.
//!
//! `altitude_profile` is a multiplicative density perturbation, a first-order Gauss-Markov
//! process in altitude: `x_0 ~ N(0,1)`, `x_{i+1} = r x_i + sqrt(1 - r^2) w_i` with
//! `r = exp(-Δh/L)`, and `factor_i = max(0.05, 1 + sigma_scale sigma_i x_i)`. It is applied
//! absolutely (`apply` absent or `absolute`), writing `{altitude_m: [...], factor: [...]}` at
//! the path (the mapping key is created if absent); its recorded inputs are the factors, named
//! `<path>@<altitude>m` (`atmosphere.density_perturbation@10000m`).
//!
//! # Applying
//!
//! `absolute` sets the value (and may create a missing final mapping key, e.g. an optional
//! `drag_scale`); `delta` adds the draw and `scale` multiplies by it, both needing an existing
//! number, or a sequence of numbers to which the one draw is applied element-wise. `absolute` on
//! a sequence is an error. `bounds: [lo, hi]` clips each draw (for a multivariate entry, one
//! `[lo, hi]` for all components or one pair per path). Parameters are applied in file order,
//! and each path may be dispersed by one entry only. The value recorded per parameter is the
//! clipped draw that was applied: the delta, the scale factor or the absolute value (one per path
//! for a multivariate entry, one per node for an altitude profile).
//!
//! # Determinism
//!
//! Every parameter of every run draws from its own generator,
//! `ChaCha8Rng::from_seed(SHA-256("canopy-dispersion-v1" || seed as u64 LE || run index as u64
//! LE || key))`, where the key is the parameter's path text (for a multivariate entry the paths
//! joined by `,`). Adding, removing or reordering parameters therefore never changes another
//! parameter's draws, runs are independent of each other and of the order they are computed
//! in, and any `(seed, run)` replays bit for bit on any platform (ChaCha and SHA-256 are fully
//! specified; the samplers are rand_distr's, whose results depend only on the generator's
//! output and IEEE arithmetic).
//!
//! # Validation
//!
//! Everything is checked by [`load_dispersions`] before any run: unknown fields, the
//! distribution parameters (sigma > 0, min < max, mode within the range, weights >= 0 summing
//! to more than 0, ordered bounds that contain the distribution's mean (bounds beside it would
//! clip nearly every draw to one edge), truncation bounds bracketing the mean, multivariate sizes,
//! a symmetric PSD covariance, altitudes strictly increasing with sigma >= 0) and every path
//! against the scenario document. Errors are [`ConfigError`]s naming
//! `file:line:column: field.path: message`, e.g.
//! `dispersions/x.yaml:12:34: parameters[3].distribution.sigma: must be > 0, got -1`.

mod dist;
mod normal_space;
pub mod overrides;
mod parse;
mod path;
mod raw;

use canopy_config::ConfigError;
use canopy_config::index::PathIndex;
use dist::Dist;
use normal_space::NormalMap;
pub use overrides::{Override, apply_overrides};
use parse::parse_dispersions;
use path::DocPath;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use raw::Apply;
use sha2::{Digest, Sha256};
use std::path::{Component, Path, PathBuf};

/// Domain-separation prefix of every per-parameter seed.
pub const SEED_DOMAIN: &[u8] = b"canopy-dispersion-v1";

/// A validated dispersion file.
#[derive(Debug, Clone)]
pub struct DispersionFile {
    /// The file it was read from.
    pub file: PathBuf,
    /// Its text, for hashing and provenance.
    pub text: String,
    /// The scenario it disperses, resolved against the dispersion file's folder.
    pub scenario: PathBuf,
    parameters: Vec<Parameter>,
    index: PathIndex,
}

#[derive(Debug, Clone)]
struct Parameter {
    /// `parameters[i]`, for error locations.
    field: String,
    /// The seed key: the path text, or the paths joined by `,`.
    key: String,
    paths: Vec<DocPath>,
    apply: Apply,
    dist: Dist,
    bounds: Option<Vec<(f64, f64)>>,
    names: Vec<String>,
    /// The same distribution as a map from standard-normal coordinates.
    map: NormalMap,
}

/// Reads and validates a dispersion file and checks every path against its scenario.
pub fn load_dispersions(path: &Path) -> Result<DispersionFile, ConfigError> {
    let text = canopy_config::read_text(path)?;
    let d = parse_dispersions(&text, path)?;
    let scenario_text = canopy_config::read_text(&d.scenario).map_err(|e| {
        if e.line == 0 {
            d.err(
                "scenario",
                format!("{} ({})", e.message, d.scenario.display()),
            )
        } else {
            e
        }
    })?;
    let doc: serde_yaml::Value =
        serde_yaml::from_str(&scenario_text).map_err(|e| serde_error(&d.scenario, e))?;
    d.check_against(&doc).map_err(|mut e| {
        e.message = format!("{} ({})", e.message, d.scenario.display());
        e
    })?;
    Ok(d)
}

/// Where the dispersion file of a scenario is looked for when none is named: `dispersions/`
/// beside the scenario's folder, inside it, and in the working directory, in that order.
pub fn search_dirs(scenario: &Path) -> Vec<PathBuf> {
    let folder = scenario
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    [
        folder.join("..").join("dispersions"),
        folder.join("dispersions"),
        PathBuf::from("dispersions"),
    ]
    .iter()
    .map(|d| normalize(d))
    .collect()
}

/// The dispersion file that names `scenario` in its [`search_dirs`]: the one with the
/// scenario's own file name when several name it, the only one otherwise. `Err` carries the
/// directories looked in and every file found (none, or several and none by that name).
pub fn find_for_scenario(scenario: &Path) -> Result<PathBuf, (Vec<PathBuf>, Vec<PathBuf>)> {
    let dirs = search_dirs(scenario);
    let found = files_naming(scenario, &dirs);
    let stem = scenario.file_stem();
    let same_name: Vec<&PathBuf> = found.iter().filter(|f| f.file_stem() == stem).collect();
    match (same_name.as_slice(), found.as_slice()) {
        ([one], _) => Ok((*one).clone()),
        ([], [one]) => Ok(one.clone()),
        _ => Err((dirs, found)),
    }
}

/// The dispersion files (`*.yaml`, `*.yml`) in `dirs` whose `scenario:` names `scenario`, each
/// once, sorted by path; files that are not valid dispersion files are passed over. Two paths
/// name the same scenario when they resolve to the same file.
pub fn files_naming(scenario: &Path, dirs: &[PathBuf]) -> Vec<PathBuf> {
    let Ok(target) = std::fs::canonicalize(scenario) else {
        return Vec::new();
    };
    let mut seen = Vec::new();
    let mut found = Vec::new();
    for dir in dirs {
        let Ok(canon) = std::fs::canonicalize(dir) else {
            continue;
        };
        if seen.contains(&canon) {
            continue;
        }
        seen.push(canon);
        let Ok(entries) = std::fs::read_dir(dir) else {
            continue;
        };
        let mut files: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "yaml" || x == "yml"))
            .collect();
        files.sort();
        for f in files {
            let named = canopy_config::read_text(&f)
                .and_then(|text| parse_dispersions(&text, &f))
                .ok()
                .and_then(|d| std::fs::canonicalize(&d.scenario).ok());
            if named.as_ref() == Some(&target) {
                found.push(f);
            }
        }
    }
    found
}

fn serde_error(file: &Path, e: serde_yaml::Error) -> ConfigError {
    canopy_config::yaml_error(file, e)
}

/// Lexically removes `.` and `name/..` pairs (`dispersions/../scenarios/x.yaml` →
/// `scenarios/x.yaml`) without touching the file system.
pub fn normalize(p: &Path) -> PathBuf {
    let mut out: Vec<Component> = Vec::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    if out.is_empty() {
        PathBuf::from(".")
    } else {
        out.iter().collect()
    }
}

/// Parses and validates dispersion bytes held in memory (everything but the scenario paths,
/// which [`DispersionFile::check_against`] checks); `file` names it in errors and anchors the
/// relative scenario path. The fuzz and property tests' entry point.
pub fn parse_dispersions_bytes(bytes: &[u8], file: &Path) -> Result<DispersionFile, ConfigError> {
    let text = canopy_config::decode_text(bytes.to_vec(), file)?;
    parse_dispersions(&text, file)
}

/// The generator of one parameter of one run (see the crate docs).
fn parameter_rng(seed: u64, index: u64, key: &str) -> ChaCha8Rng {
    let mut h = Sha256::new();
    h.update(SEED_DOMAIN);
    h.update(seed.to_le_bytes());
    h.update(index.to_le_bytes());
    h.update(key.as_bytes());
    let digest: [u8; 32] = h.finalize().into();
    ChaCha8Rng::from_seed(digest)
}

impl Parameter {
    /// The clipped draw of run `index` of campaign `seed`.
    fn draw(&self, seed: u64, index: u64) -> Vec<f64> {
        let mut rng = parameter_rng(seed, index, &self.key);
        let mut v = self.dist.sample(&mut rng);
        if let Some(b) = &self.bounds {
            for (x, (lo, hi)) in v.iter_mut().zip(b) {
                *x = x.clamp(*lo, *hi);
            }
        }
        v
    }

    fn clip(&self, v: &mut [f64]) {
        if let Some(b) = &self.bounds {
            for (x, (lo, hi)) in v.iter_mut().zip(b) {
                *x = x.clamp(*lo, *hi);
            }
        }
    }
}

impl DispersionFile {
    fn err(&self, path: &str, message: impl Into<String>) -> ConfigError {
        let (line, column) = self.index.locate(path).unwrap_or((1, 1));
        ConfigError {
            file: self.file.clone(),
            line,
            column,
            path: path.to_string(),
            message: message.into(),
        }
    }

    /// Column names (without an "in." prefix) of the applied values, in file order.
    pub fn input_names(&self) -> Vec<String> {
        self.parameters
            .iter()
            .flat_map(|p| p.names.iter().cloned())
            .collect()
    }

    /// For each input of [`Self::input_names`] (same order): the scenario path it was drawn for
    /// and how the draw is applied (`absolute`, `delta`, `scale`), so a reader can tell a value
    /// or offset in the path's unit from a dimensionless scale factor.
    pub fn input_sources(&self) -> Vec<(String, &'static str)> {
        self.parameters
            .iter()
            .flat_map(|p| {
                p.names.iter().enumerate().map(|(j, _)| {
                    let path = p.paths.get(j).unwrap_or(&p.paths[0]);
                    (path.text.clone(), p.apply.name())
                })
            })
            .collect()
    }

    /// Checks every path against the scenario document (called by load_dispersions too).
    pub fn check_against(&self, scenario: &serde_yaml::Value) -> Result<(), ConfigError> {
        let run_time = canopy_config::run_time_paths(scenario);
        for p in &self.parameters {
            for (j, dp) in p.paths.iter().enumerate() {
                if let Some((_, why)) = run_time.iter().find(|(path, _)| *path == dp.text) {
                    let at = if self.listed(p) {
                        format!("{}.path[{j}]", p.field)
                    } else {
                        format!("{}.path", p.field)
                    };
                    return Err(self.err(
                        &at,
                        format!(
                            "`{}` is {why}, so a dispersed value would never be flown; disperse what it is chosen from instead",
                            dp.text
                        ),
                    ));
                }
            }
            let profile = matches!(p.dist, Dist::AltitudeProfile { .. });
            for (j, dp) in p.paths.iter().enumerate() {
                dp.check_on_load(scenario, p.apply, profile).map_err(|m| {
                    let at = if self.listed(p) {
                        format!("{}.path[{j}]", p.field)
                    } else {
                        format!("{}.path", p.field)
                    };
                    self.err(&at, m)
                })?;
            }
        }
        Ok(())
    }

    fn listed(&self, p: &Parameter) -> bool {
        matches!(p.dist, Dist::MultivariateNormal { .. })
    }

    /// Draws run `index` of campaign `seed` and applies it to `scenario`; returns (name, value applied) in input_names() order.
    pub fn apply(
        &self,
        seed: u64,
        index: u64,
        scenario: &mut serde_yaml::Value,
    ) -> Result<Vec<(String, f64)>, String> {
        let mut out = Vec::with_capacity(self.parameters.iter().map(|p| p.names.len()).sum());
        for p in &self.parameters {
            let v = p.draw(seed, index);
            let fail = |m: String| format!("{} ({}): {m}", p.field, p.key);
            match &p.dist {
                Dist::AltitudeProfile { altitude_m, .. } => p.paths[0]
                    .apply_profile(scenario, altitude_m, &v)
                    .map_err(fail)?,
                _ => {
                    for (dp, x) in p.paths.iter().zip(&v) {
                        dp.apply_number(scenario, p.apply, *x).map_err(fail)?;
                    }
                }
            }
            out.extend(p.names.iter().cloned().zip(v));
        }
        Ok(out)
    }
}

/// The standard-normal space of a dispersion file (see `normal_space.rs` for each kind's map):
/// one N(0, 1) coordinate per input of [`DispersionFile::input_names`], in the same order.
impl DispersionFile {
    /// Number of standard-normal coordinates (= number of inputs).
    pub fn normal_dim(&self) -> usize {
        self.parameters.iter().map(|p| p.names.len()).sum()
    }

    /// The applied (clipped) values at standard-normal coordinates `u`, in input order; `u ~
    /// N(0, I)` gives each parameter's distribution exactly, clipping included.
    pub fn values_from_normal(&self, u: &[f64]) -> Vec<f64> {
        assert_eq!(u.len(), self.normal_dim(), "one coordinate per input");
        let mut out = Vec::with_capacity(u.len());
        let mut at = 0;
        for p in &self.parameters {
            let w = p.names.len();
            let mut v = p.map.map_from_normal(&u[at..at + w]);
            p.clip(&mut v);
            out.extend(v);
            at += w;
        }
        out
    }

    /// Standard-normal coordinates of applied values (the inverse of
    /// [`Self::values_from_normal`] where it is one-to-one; a representative elsewhere).
    pub fn normal_from_values(&self, values: &[f64]) -> Vec<f64> {
        assert_eq!(values.len(), self.normal_dim(), "one value per input");
        let mut out = Vec::with_capacity(values.len());
        let mut at = 0;
        for p in &self.parameters {
            let w = p.names.len();
            out.extend(p.map.to_normal(&values[at..at + w]));
            at += w;
        }
        out
    }

    /// Applies the values at standard-normal coordinates `u` to `scenario`; returns (name,
    /// value applied) in input order, as [`Self::apply`] does for a plain Monte Carlo run.
    pub fn apply_normal(
        &self,
        u: &[f64],
        scenario: &mut serde_yaml::Value,
    ) -> Result<Vec<(String, f64)>, String> {
        if u.len() != self.normal_dim() {
            return Err(format!(
                "{} standard-normal coordinates for {} inputs",
                u.len(),
                self.normal_dim()
            ));
        }
        let values = self.values_from_normal(u);
        self.apply_values(&values, scenario)
    }

    /// Applies given values (in input order) to `scenario`.
    pub fn apply_values(
        &self,
        values: &[f64],
        scenario: &mut serde_yaml::Value,
    ) -> Result<Vec<(String, f64)>, String> {
        let mut out = Vec::with_capacity(values.len());
        let mut at = 0;
        for p in &self.parameters {
            let w = p.names.len();
            let v = &values[at..at + w];
            at += w;
            let fail = |m: String| format!("{} ({}): {m}", p.field, p.key);
            match &p.dist {
                Dist::AltitudeProfile { altitude_m, .. } => p.paths[0]
                    .apply_profile(scenario, altitude_m, v)
                    .map_err(fail)?,
                _ => {
                    for (dp, x) in p.paths.iter().zip(v) {
                        dp.apply_number(scenario, p.apply, *x).map_err(fail)?;
                    }
                }
            }
            out.extend(p.names.iter().cloned().zip(v.iter().copied()));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests;
