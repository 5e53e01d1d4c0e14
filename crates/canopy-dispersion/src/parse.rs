//! Dispersion text parsed and validated into a [`DispersionFile`], one parameter at a time:
//! its paths, its distribution, how it is applied and its bounds.

use crate::dist::{self, Dist};
use crate::normal_space::NormalMap;
use crate::path::DocPath;
use crate::raw::{Apply, RawBounds, RawDistribution, RawFile, RawParameter, RawPath};
use crate::{DispersionFile, Parameter, normalize};
use canopy_config::ConfigError;
use canopy_config::index::PathIndex;
use std::path::{Path, PathBuf};

/// Parses and validates dispersion text (everything but the scenario paths); `file` names it in
/// errors and anchors the relative scenario path.
pub(crate) fn parse_dispersions(text: &str, file: &Path) -> Result<DispersionFile, ConfigError> {
    parse_dispersions_document(text, file, None)
}

/// [`parse_dispersions`] of `document` (the file's document with overrides applied) when
/// given, else of `text`; errors are located in `text`, the file as written.
pub(crate) fn parse_dispersions_document(
    text: &str,
    file: &Path,
    document: Option<serde_yaml::Value>,
) -> Result<DispersionFile, ConfigError> {
    let index = PathIndex::build(text).map_err(|e| canopy_config::syntax_error(file, e))?;
    let mut d = DispersionFile {
        file: file.to_path_buf(),
        text: text.to_string(),
        scenario: PathBuf::new(),
        parameters: Vec::new(),
        index,
    };
    if d.index.is_empty() {
        return Err(d.err(
            "",
            "the file is empty; a dispersion file needs `scenario` and `parameters`",
        ));
    }
    let raw: RawFile = match document {
        Some(doc) => serde_yaml::from_value(doc),
        None => serde_yaml::from_str(text),
    }
    .map_err(|e| canopy_config::yaml_error_indexed(file, e, &d.index))?;
    let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
    if raw.scenario.trim().is_empty() {
        return Err(d.err("scenario", "must name the scenario file"));
    }
    d.scenario = normalize(&dir.join(&raw.scenario));
    let mut keys: Vec<(String, String)> = Vec::new(); // path text, field that dispersed it
    for (i, p) in raw.parameters.iter().enumerate() {
        let parameter = parameter(&d, &format!("parameters[{i}]"), p, &mut keys)?;
        d.parameters.push(parameter);
    }
    Ok(d)
}

/// One validated parameter, `field` (`parameters[i]`) naming it in errors; `keys` holds the
/// paths the earlier parameters dispersed, and gains this one's.
fn parameter(
    d: &DispersionFile,
    field: &str,
    p: &RawParameter,
    keys: &mut Vec<(String, String)>,
) -> Result<Parameter, ConfigError> {
    let listed = matches!(p.path, RawPath::Many(_));
    let paths = parameter_paths(d, field, &p.path, keys)?;
    let dist = Dist::from_raw(&p.distribution).map_err(|(f, m)| {
        let at = if f.is_empty() {
            format!("{field}.distribution")
        } else {
            format!("{field}.distribution.{f}")
        };
        d.err(&at, m)
    })?;
    let multivariate = matches!(p.distribution, RawDistribution::MultivariateNormal { .. });
    let profile = matches!(p.distribution, RawDistribution::AltitudeProfile { .. });
    if multivariate && !listed {
        return Err(d.err(
            &format!("{field}.path"),
            format!(
                "a multivariate_normal needs a list of {} paths",
                dist.width()
            ),
        ));
    }
    if multivariate && paths.len() != dist.width() {
        return Err(d.err(
            &format!("{field}.path"),
            format!(
                "{} paths but the distribution's mean has {} entries",
                paths.len(),
                dist.width()
            ),
        ));
    }
    if listed && !multivariate {
        return Err(d.err(
            &format!("{field}.path"),
            "a list of paths needs a multivariate_normal distribution; give one path",
        ));
    }
    let apply = match (p.apply, profile) {
        (None | Some(Apply::Absolute), true) => Apply::Absolute,
        (Some(a), true) => {
            return Err(d.err(
                &format!("{field}.apply"),
                format!("an altitude_profile is applied absolutely (it writes the density factor table), not `{}`", a.name()),
            ));
        }
        (Some(a), false) => a,
        (None, false) => {
            return Err(d.err(field, "missing `apply` (absolute, delta or scale)"));
        }
    };
    let bounds = parameter_bounds(d, field, p, profile, paths.len())?;
    let key = paths
        .iter()
        .map(|p| p.text.as_str())
        .collect::<Vec<_>>()
        .join(",");
    let names = match &dist {
        Dist::AltitudeProfile { altitude_m, .. } => altitude_m
            .iter()
            .map(|h| format!("{}@{}m", paths[0].text, h))
            .collect(),
        _ => paths.iter().map(|p| p.text.clone()).collect(),
    };
    let map = NormalMap::new(&p.distribution, &dist);
    Ok(Parameter {
        field: field.to_string(),
        key,
        paths,
        apply,
        dist,
        bounds,
        names,
        map,
    })
}

/// The parameter's paths, parsed, each refused if an earlier parameter dispersed it.
fn parameter_paths(
    d: &DispersionFile,
    field: &str,
    path: &RawPath,
    keys: &mut Vec<(String, String)>,
) -> Result<Vec<DocPath>, ConfigError> {
    let (texts, listed): (Vec<&String>, bool) = match path {
        RawPath::One(s) => (vec![s], false),
        RawPath::Many(v) => (v.iter().collect(), true),
    };
    let mut paths = Vec::new();
    for (j, t) in texts.iter().enumerate() {
        let at = if listed {
            format!("{field}.path[{j}]")
        } else {
            format!("{field}.path")
        };
        let dp = DocPath::parse(t).map_err(|m| d.err(&at, m))?;
        if let Some((_, other)) = keys.iter().find(|(k, _)| k == *t) {
            return Err(d.err(
                &at,
                format!(
                    "`{t}` is already dispersed by {other}; each path may be dispersed by one entry"
                ),
            ));
        }
        keys.push((t.to_string(), field.to_string()));
        paths.push(dp);
    }
    if paths.is_empty() {
        return Err(d.err(&format!("{field}.path"), "needs at least one path"));
    }
    Ok(paths)
}

/// The clipping bounds, one pair per path (`n` of them): ordered, and containing the
/// distribution's mean. An altitude profile takes none.
fn parameter_bounds(
    d: &DispersionFile,
    field: &str,
    p: &RawParameter,
    profile: bool,
    n: usize,
) -> Result<Option<Vec<(f64, f64)>>, ConfigError> {
    let bounds = match &p.bounds {
        None => None,
        Some(_) if profile => {
            return Err(d.err(
                &format!("{field}.bounds"),
                "an altitude_profile takes no bounds (its factors are floored at 0.05)",
            ));
        }
        Some(RawBounds::One(b)) => Some(vec![(b[0], b[1]); n]),
        Some(RawBounds::PerPath(v)) => {
            if v.len() != n {
                return Err(d.err(
                    &format!("{field}.bounds"),
                    format!("{} bounds pairs for {} paths", v.len(), n),
                ));
            }
            Some(v.iter().map(|b| (b[0], b[1])).collect())
        }
    };
    if let Some(b) = &bounds {
        for (j, (lo, hi)) in b.iter().enumerate() {
            let at = match &p.bounds {
                Some(RawBounds::PerPath(_)) => format!("{field}.bounds[{j}]"),
                _ => format!("{field}.bounds"),
            };
            if lo.is_nan() || hi.is_nan() || !(lo < hi) {
                return Err(d.err(
                    &at,
                    format!("bounds must be ordered [low, high] with low < high, got [{lo}, {hi}]"),
                ));
            }
            if let Some(mean) = dist::raw_mean(&p.distribution).and_then(|m| m.get(j).copied())
                && !(*lo <= mean && mean <= *hi)
            {
                return Err(
                    d.err(&at, format!("bounds [{lo}, {hi}] exclude the distribution's mean {mean}; nearly every draw would be clipped to one bound"))
                );
            }
        }
    }
    Ok(bounds)
}
