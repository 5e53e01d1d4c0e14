//! Overrides (`canopy run --set PATH=VALUE`): values written into the scenario document, or
//! into the dispersion file's, before any dispersion is drawn.
//!
//! `PATH` is a path of the dispersion path language (`events.mortar_fire.trigger.above`,
//! `bodies.lander.controller.bank_schedule.bank_deg[2]`); a path that starts with
//! `dispersions.` addresses the dispersion file instead (`dispersions.parameters[0].distribution.sigma`),
//! except its `scenario`. `VALUE` is one YAML scalar or flow value (`0.5`, `mach`, `[1, 2]`,
//! `{quantity: time, above: 2}`), and must be of the kind the path holds (a number for a
//! number, text for text, a sequence for a sequence...; anything where the path is a missing
//! optional key). Overrides are applied in the order given, to the scenario before the
//! dispersions: a dispersed `delta` or `scale` parameter on an overridden path applies on top
//! of the overridden nominal. The overridden scenario is then validated as a whole (and its
//! guidance reference rebuilt from the overridden nominal), so a value the format refuses is
//! refused before any run, located at the field in the file.
//!
//! An override is recorded as `PATH=VALUE` with the value in JSON (a YAML flow value that reads
//! back the same), so the record is canonical and can be passed to `--set` again.

use crate::DispersionFile;
use crate::parse::parse_dispersions_document;
use crate::path::{DocPath, describe};
use canopy_config::{ConfigError, ScenarioSource};
use serde_yaml::Value;
use std::fmt;

/// The prefix of a path into the dispersion file.
pub const DISPERSIONS_PREFIX: &str = "dispersions.";

/// One `PATH=VALUE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The path as given (`dispersions.` first when it addresses the dispersion file).
    pub path: String,
    /// The value.
    pub value: Value,
    doc_path: DocPath,
}

impl Override {
    /// Parses `PATH=VALUE` (split at the first `=`).
    pub fn parse(arg: &str) -> Result<Override, String> {
        let Some((path, value)) = arg.split_once('=') else {
            return Err(format!(
                "`{arg}`: expected PATH=VALUE, e.g. events.mortar_fire.trigger.above=1.5"
            ));
        };
        let path = path.trim();
        let inner = path.strip_prefix(DISPERSIONS_PREFIX).unwrap_or(path);
        let doc_path = DocPath::parse(inner).map_err(|e| format!("`{arg}`: {e}"))?;
        if value.trim().is_empty() {
            return Err(format!("`{arg}`: no value after `=`"));
        }
        let value: Value = serde_yaml::from_str(value)
            .map_err(|e| format!("`{arg}`: the value is not YAML: {e}"))?;
        check_value(&value).map_err(|e| format!("`{arg}`: {e}"))?;
        Ok(Override {
            path: path.to_string(),
            value,
            doc_path,
        })
    }

    /// Whether it addresses the dispersion file.
    pub fn targets_dispersions(&self) -> bool {
        self.path.starts_with(DISPERSIONS_PREFIX)
    }

    /// The value as canonical text (JSON, which YAML reads back as the same value).
    pub fn value_text(&self) -> String {
        serde_json::to_string(&self.value).unwrap_or_else(|_| "null".into())
    }
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.path, self.value_text())
    }
}

/// Finite numbers, no tags, at any depth.
fn check_value(v: &Value) -> Result<(), String> {
    match v {
        Value::Number(n) if n.as_f64().is_some_and(|x| !x.is_finite()) => {
            Err(format!("{n} is not a finite number"))
        }
        Value::Tagged(_) => Err("a tagged value is not accepted".into()),
        Value::Sequence(s) => s.iter().try_for_each(check_value),
        Value::Mapping(m) => m.values().try_for_each(check_value),
        _ => Ok(()),
    }
}

/// The canonical record of a list of overrides: one `PATH=VALUE` each, in the order applied.
pub fn records(list: &[Override]) -> Vec<String> {
    list.iter().map(ToString::to_string).collect()
}

/// Sets every override of `list` in `doc`, checking each path and the kind of each value;
/// `what` names the document in messages (`the scenario`, `the dispersion file`).
fn set_all<'o>(
    doc: &mut Value,
    list: impl Iterator<Item = &'o Override>,
    what: &str,
    fail: &dyn Fn(&Override, String) -> ConfigError,
    refused: &dyn Fn(&str) -> Option<String>,
) -> Result<(), ConfigError> {
    for o in list {
        let p = &o.doc_path;
        if let Some(why) = refused(&p.text) {
            return Err(fail(o, why));
        }
        let old = p.get(doc).map_err(|m| {
            fail(
                o,
                m.replace("is not in the scenario", &format!("is not in {what}")),
            )
        })?;
        if let Some(old) = old
            && !matches!(old, Value::Null)
            && std::mem::discriminant(old) != std::mem::discriminant(&o.value)
        {
            return Err(fail(
                o,
                format!(
                    "`{}` holds {} in {what}, and {} cannot replace it",
                    p.text,
                    describe(old),
                    describe(&o.value)
                ),
            ));
        }
        p.set_value(doc, o.value.clone()).map_err(|m| fail(o, m))?;
    }
    Ok(())
}

/// The overrides an error at field `path` comes from: those on the field, on a field inside
/// it or around it; all of them when none is.
fn blamed(list: &[&Override], path: &str) -> String {
    let near = |o: &&&Override| {
        let t = &o.doc_path.text;
        !path.is_empty() && (path.starts_with(t.as_str()) || t.starts_with(path))
    };
    let hit: Vec<String> = list.iter().filter(near).map(ToString::to_string).collect();
    let names = if hit.is_empty() {
        list.iter().map(ToString::to_string).collect()
    } else {
        hit
    };
    names
        .iter()
        .map(|n| format!("--set {n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Applies `list` to the scenario (paths without `dispersions.`) and to the dispersion file
/// (paths with it), in order, and rebuilds both: the scenario validated whole with its guidance
/// reference rebuilt from the overridden nominal, the dispersion file validated as at load.
/// Refused, before anything runs: a path given twice, a path that is not in its document, a
/// value of another kind than the path holds, a path the simulation sets itself, the
/// dispersion file's `scenario`, a dispersion override without a dispersion file, and any value
/// the format refuses; every error names the file, the place and the override.
pub fn apply_overrides(
    source: ScenarioSource,
    dispersions: Option<DispersionFile>,
    list: &[Override],
) -> Result<(ScenarioSource, Option<DispersionFile>), ConfigError> {
    if list.is_empty() {
        return Ok((source, dispersions));
    }
    for (i, o) in list.iter().enumerate() {
        if list[..i].iter().any(|e| e.path == o.path) {
            return Err(scenario_error(
                &source,
                o,
                format!("`{}` is set twice", o.path),
            ));
        }
    }
    let (on_disp, on_scenario): (Vec<&Override>, Vec<&Override>) =
        list.iter().partition(|o| o.targets_dispersions());
    let source = if on_scenario.is_empty() {
        source
    } else {
        let mut doc = source.document.clone();
        let run_time = canopy_config::run_time_paths(&source.document);
        let refused = |p: &str| {
            run_time.iter().find(|(r, _)| r == p).map(|(_, why)| {
                format!("`{p}` is {why}, so an overridden value would never be flown")
            })
        };
        let fail = |o: &Override, m: String| scenario_error(&source, o, m);
        set_all(
            &mut doc,
            on_scenario.iter().copied(),
            "the scenario",
            &fail,
            &refused,
        )?;
        source.overridden(doc).map_err(|mut e| {
            // serde names no field for a key it does not know: place it at the override's
            if e.path.is_empty()
                && let Some(o) = unplaced(&on_scenario, &e.message)
            {
                (e.line, e.column) = source.locate(&o.doc_path.text).unwrap_or((0, 0));
                e.path = o.path.clone();
            }
            e.message = format!("{} (after {})", e.message, blamed(&on_scenario, &e.path));
            e
        })?
    };
    let dispersions = match (dispersions, on_disp.first()) {
        (d, None) => d,
        (None, Some(o)) => {
            return Err(scenario_error(
                &source,
                o,
                "a `dispersions.` path needs a dispersion file (--dispersions FILE)".into(),
            ));
        }
        (Some(d), Some(_)) => Some(override_dispersions(&d, &on_disp)?),
    };
    // an absolute dispersion replaces the value in every run: the override would never fly
    if let Some(d) = &dispersions {
        let sources = d.input_sources();
        for o in &on_scenario {
            if let Some((p, _)) = sources
                .iter()
                .find(|(p, apply)| *apply == "absolute" && *p == o.doc_path.text)
            {
                return Err(scenario_error(
                    &source,
                    o,
                    format!(
                        "`{p}` is dispersed with `apply: absolute` by {}, which replaces the overridden value in every run; override its distribution instead (dispersions.parameters[i].distribution...)",
                        d.file.display()
                    ),
                ));
            }
        }
    }
    Ok((source, dispersions))
}

/// The override an error without a field comes from: the one whose last key is the unknown
/// field the message names, or the only one.
fn unplaced<'o>(list: &[&'o Override], message: &str) -> Option<&'o Override> {
    let field = message
        .strip_prefix("unknown field `")
        .and_then(|r| r.split_once('`'))
        .map(|(f, _)| f);
    match field {
        Some(f) => list
            .iter()
            .find(|o| o.doc_path.text == f || o.doc_path.text.ends_with(&format!(".{f}")))
            .copied(),
        None if list.len() == 1 => Some(list[0]),
        None => None,
    }
}

/// An error of override `o` located in the scenario file.
fn scenario_error(source: &ScenarioSource, o: &Override, m: String) -> ConfigError {
    let (line, column) = source.locate(&o.doc_path.text).unwrap_or((0, 0));
    ConfigError {
        file: source.file.clone(),
        line,
        column,
        path: o.path.clone(),
        message: format!("--set {o}: {m}"),
    }
}

/// The dispersion file `d` with `list` (its `dispersions.` overrides) applied.
fn override_dispersions(
    d: &DispersionFile,
    list: &[&Override],
) -> Result<DispersionFile, ConfigError> {
    let fail = |o: &Override, m: String| {
        let (line, column) = d.index.locate(&o.doc_path.text).unwrap_or((0, 0));
        ConfigError {
            file: d.file.clone(),
            line,
            column,
            path: o.path.clone(),
            message: format!("--set {o}: {m}"),
        }
    };
    let mut doc: Value =
        serde_yaml::from_str(&d.text).map_err(|e| canopy_config::yaml_error(&d.file, e))?;
    let refused = |p: &str| {
        (p == "scenario" || p.starts_with("scenario.") || p.starts_with("scenario["))
            .then(|| "the dispersion file's `scenario` is not overridden: name the scenario on the command line".to_string())
    };
    set_all(
        &mut doc,
        list.iter().copied(),
        "the dispersion file",
        &fail,
        &refused,
    )?;
    parse_dispersions_document(&d.text, &d.file, Some(doc)).map_err(|mut e| {
        e.message = format!("{} (after {})", e.message, blamed(list, &e.path));
        e
    })
}
