//! canopy-config: scenario files (YAML) into validated [`canopy_sim::Scenario`]s.
//!
//! Parsing goes through serde into the raw structs of [`raw`], then into domain types in one
//! place ([`convert`]); unknown fields are errors, and every error names the file, line,
//! column and field path (`scenarios/x.yaml:41:9: lines.riser.stiffness_n_per_m: must be > 0,
//! got -5`). Locations of checks made after deserialisation come from [`index::PathIndex`].

pub mod convert;
pub mod csv;
pub mod index;
pub mod inflation;
#[allow(missing_docs)] // fields mirror the file format documented in docs/scenario-format.md
pub mod raw;

use std::fmt;
use std::path::{Path, PathBuf};

pub use convert::{DeployEnvelope, LoadedScenario, ReportSettings, ScenarioSource, Target};

/// Largest scenario file accepted, bytes (a scenario is a few kB; this refuses garbage early).
pub const MAX_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// A scenario that could not be loaded: where and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// File the problem is in.
    pub file: PathBuf,
    /// Line, 1-based (0 when the file could not be read at all; shown as `file: message`).
    pub line: usize,
    /// Column, 1-based.
    pub column: usize,
    /// Field path (`lines.riser.stiffness_n_per_m`), empty for syntax errors.
    pub path: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // line 0: the file was never opened or read, so there is no place in it to name
        if self.line == 0 {
            write!(f, "{}: ", self.file.display())?;
        } else {
            write!(f, "{}:{}:{}: ", self.file.display(), self.line, self.column)?;
        }
        if !self.path.is_empty() {
            write!(f, "{}: ", self.path)?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for ConfigError {}

/// Scenario values that the simulation sets for itself while it runs, with what sets them: a
/// dispersion of one would be recorded as applied and then overwritten, so it is refused. Today
/// that is the threshold the guidance's separation rule chooses (`guidance.separation`).
pub fn run_time_paths(document: &serde_yaml::Value) -> Vec<(String, &'static str)> {
    let mut paths = Vec::new();
    if let Some(event) = document
        .get("guidance")
        .and_then(|g| g.get("separation"))
        .and_then(|s| s.get("event"))
        .and_then(|e| e.as_str())
    {
        paths.push((
            format!("events.{event}.trigger.below"),
            "chosen at run time by guidance.separation",
        ));
    }
    paths
}

/// Reads and converts a scenario file; CSV tables it names are read relative to its folder.
pub fn load_scenario(path: &Path) -> Result<LoadedScenario, ConfigError> {
    let text = read_text(path)?;
    convert::parse_scenario(&text, path)
}

/// The name among `candidates` closest to `name` by edit distance, when close enough to be a
/// likely misspelling of it (at most one edit in three characters, at least one allowed).
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::damerau_levenshtein(name, c), c))
        .filter(|(d, c)| *d > 0 && *d <= (name.chars().count().max(c.chars().count()) / 3).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// A serde message naming an unknown field or variant and the expected ones (``unknown field
/// `stifness_n_per_m`, expected one of `a`, `b`, ...``), with `; did you mean `...`?` added
/// when one of the expected names is close to the unknown one.
pub fn with_suggestion(message: &str) -> String {
    let ticked = |s: &str| -> Vec<String> {
        s.split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect()
    };
    let Some(rest) = message
        .strip_prefix("unknown field `")
        .or_else(|| message.strip_prefix("unknown variant `"))
    else {
        return message.to_string();
    };
    let Some((name, tail)) = rest.split_once('`') else {
        return message.to_string();
    };
    let Some(at) = tail.find("expected") else {
        return message.to_string();
    };
    let expected = ticked(&tail[at..]);
    match did_you_mean(name, expected.iter().map(String::as_str)) {
        Some(s) => format!("{message}; did you mean `{s}`?"),
        None => message.to_string(),
    }
}

/// Whether `document` deserialises as a scenario (field names and types; no value checks),
/// or the message, with a suggestion for a misspelt field, and the field path when one can be
/// found: what a dispersion that writes a key the scenario does not set is checked with.
pub fn check_document(document: &serde_yaml::Value) -> Result<(), String> {
    use serde::Deserialize;
    raw::RawScenario::deserialize(document)
        .map(|_| ())
        .map_err(|e| {
            let message = with_suggestion(&plain_types(&e.to_string()));
            match unknown_key_path(document, &message) {
                Some(path) => format!("{path}: {message}"),
                None => message,
            }
        })
}

/// For an ``unknown field `NAME` `` message, the dotted path of the first key `NAME` in
/// `document` (a deserialiser working on a document in memory names no path itself).
pub fn unknown_key_path(document: &serde_yaml::Value, message: &str) -> Option<String> {
    fn find(v: &serde_yaml::Value, name: &str, at: &str) -> Option<String> {
        let join = |k: &str| {
            if at.is_empty() {
                k.to_string()
            } else {
                format!("{at}.{k}")
            }
        };
        match v {
            serde_yaml::Value::Mapping(m) => m.iter().find_map(|(k, v)| {
                let k = k.as_str()?;
                if k == name {
                    Some(join(k))
                } else {
                    find(v, name, &join(k))
                }
            }),
            serde_yaml::Value::Sequence(s) => s
                .iter()
                .enumerate()
                .find_map(|(i, v)| find(v, name, &format!("{at}[{i}]"))),
            serde_yaml::Value::Tagged(t) => find(&t.value, name, at),
            _ => None,
        }
    }
    let name = message
        .strip_prefix("unknown field `")?
        .split_once('`')?
        .0;
    find(document, name, "")
}

/// [`yaml_error`], with an unknown field placed where it is written: inside a tagged mapping
/// (`integrator: {method: ...}`, an aero model's `type:`) serde has buffered the content and
/// reports the enclosing mapping or the document's start, and no path. When `index` holds
/// exactly one key of that name under the path serde gives, the error takes that key's line,
/// column and full path.
pub fn yaml_error_indexed(
    file: &Path,
    e: serde_yaml::Error,
    index: &index::PathIndex,
) -> ConfigError {
    let mut err = yaml_error(file, e);
    let field = err
        .message
        .strip_prefix("unknown field `")
        .and_then(|rest| rest.split_once('`'))
        .map(|(name, _)| name.to_string());
    if let Some(name) = field
        && let Some((path, (line, column))) = index.unique_key_under(&err.path, &name)
    {
        (err.path, err.line, err.column) = (path, line, column);
    }
    err
}

/// A serde YAML error as a located [`ConfigError`] in `file` (serde's own trailing
/// " at line L column C" dropped, since the location leads the message).
pub fn yaml_error(file: &Path, e: serde_yaml::Error) -> ConfigError {
    let (line, column) = e
        .location()
        .map(|l| (l.line(), l.column()))
        .unwrap_or((1, 1));
    let mut message = e.to_string();
    if let Some(i) = message.rfind(" at line ") {
        message.truncate(i);
    }
    let mut message = plain_types(&message);
    // serde leads with the field path (`parts.payload.mass_kg: ...`): keep it as the path
    let mut path = String::new();
    if let Some((p, rest)) = message.split_once(": ")
        && !p.is_empty()
        && !p.contains(char::is_whitespace)
    {
        (path, message) = (p.to_string(), rest.to_string());
    }
    let message = with_suggestion(&message);
    ConfigError {
        file: file.to_path_buf(),
        line,
        column,
        path,
        message,
    }
}

/// What a file must hold where serde names one of the internal `Raw*` types of [`raw`] (or of
/// the dispersion crate's file format): `invalid type: sequence, expected struct RawFile`
/// becomes `invalid type: sequence, expected a mapping with `scenario` and `parameters` (a
/// dispersion file)`.
fn plain_types(message: &str) -> String {
    fn plain(kind: &str, name: &str) -> String {
        let named = match name {
            "RawScenario" => {
                "a mapping with `name`, `planet`, `atmosphere`, `parts` and `bodies` (a scenario file)"
            }
            "RawFile" => "a mapping with `scenario` and `parameters` (a dispersion file)",
            "RawParameter" => {
                "a mapping with `path`, `distribution` and optionally `apply` and `bounds`"
            }
            "RawInertia" => "[Ixx, Iyy, Izz] or a 3x3 matrix",
            "RawPath" => "a path or a list of paths",
            "RawBounds" => "[min, max], or a list of one [min, max] per path",
            "RawPlanet" => "a mapping with `model`",
            "RawAero" | "RawDistribution" => "a mapping with `type`",
            "RawIntegrator" => "a mapping with `method`",
            "RawVelocityFrame" => "`inertial` or `planet_relative`",
            "RawAction" => {
                "one action: a mapping with one key naming it (`detach: {...}`), or `end_run`"
            }
            "RawShape" => "a mapping with one key naming the shape (`sphere: {...}`)",
            _ if kind.contains("untagged") => "one of the forms the format describes",
            _ if kind.contains("enum") => "one of the kinds the format describes",
            _ => "a mapping",
        };
        named.to_string()
    }
    let mut out = message.to_string();
    for lead in [
        "data did not match any variant of untagged enum ",
        "internally tagged enum ",
        "untagged enum ",
        "struct ",
        "enum ",
    ] {
        while let Some(i) = out.find(&format!("{lead}Raw")) {
            let start = i + lead.len();
            let end = out[start..]
                .find(|c: char| !c.is_ascii_alphanumeric())
                .map_or(out.len(), |j| start + j);
            let name = out[start..end].to_string();
            let text = plain(lead, &name);
            let text = if lead.starts_with("data did not") {
                format!("expected {text}")
            } else {
                text
            };
            out.replace_range(i..end, &text);
        }
    }
    out
}

/// A YAML syntax error (or a refused structure: too deep, an alias bomb) found while indexing
/// `file`, as a located [`ConfigError`].
pub fn syntax_error(file: &Path, e: index::IndexError) -> ConfigError {
    let message = if e.path.is_empty() {
        format!("YAML syntax: {}", e.message)
    } else {
        e.message
    };
    ConfigError {
        file: file.to_path_buf(),
        line: e.line,
        column: e.col,
        path: e.path,
        message,
    }
}

/// Reads a scenario file once, for building many dispersed variants of it.
pub fn load_source(path: &Path) -> Result<ScenarioSource, ConfigError> {
    let text = read_text(path)?;
    ScenarioSource::new(&text, path)
}

/// Reads a text file with the size and encoding checks every input gets. Only regular files
/// are read (a FIFO or `/dev/zero` named as a table would block or never end), and never more
/// than [`MAX_FILE_BYTES`] + 1 bytes whatever the file system says its size is.
pub fn read_text(path: &Path) -> Result<String, ConfigError> {
    use std::io::Read;
    let fail = |message: String| ConfigError {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        path: String::new(),
        message,
    };
    let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    if !meta.is_file() {
        return Err(fail("cannot read: not a regular file".into()));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(fail(format!(
            "file is {} bytes, more than the {} accepted",
            meta.len(),
            MAX_FILE_BYTES
        )));
    }
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(format!("cannot read: {e}")))?;
    decode_text(bytes, path)
}

/// Checks bytes read from `file` (or received in memory) as scenario or dispersion text: at
/// most [`MAX_FILE_BYTES`], valid UTF-8; an encoding error is located at its line and column.
pub fn decode_text(bytes: Vec<u8>, file: &Path) -> Result<String, ConfigError> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(ConfigError {
            file: file.to_path_buf(),
            line: 0,
            column: 0,
            path: String::new(),
            message: format!("more than the {MAX_FILE_BYTES} bytes accepted"),
        });
    }
    String::from_utf8(bytes).map_err(|e| {
        let upto = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = upto.iter().filter(|b| **b == b'\n').count() + 1;
        let col = upto.iter().rev().take_while(|b| **b != b'\n').count() + 1;
        ConfigError {
            file: file.to_path_buf(),
            line,
            column: col,
            path: String::new(),
            message: "not valid UTF-8 text".into(),
        }
    })
}

/// Parses and validates a scenario held in memory (the fuzz and property tests' entry point);
/// `file` names it in errors and anchors its CSV tables, exactly as [`load_scenario`] does.
pub fn parse_scenario_bytes(bytes: &[u8], file: &Path) -> Result<LoadedScenario, ConfigError> {
    let text = decode_text(bytes.to_vec(), file)?;
    convert::parse_scenario(&text, file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn internal_type_names_never_reach_an_error() {
        let e = parse_scenario_bytes(b"- name: x\n", Path::new("s.yaml")).unwrap_err();
        assert!(
            e.message.contains("expected a mapping with `name`, `planet`, `atmosphere`, `parts` and `bodies` (a scenario file)"),
            "{e}"
        );
        assert!(!e.to_string().contains("Raw"), "{e}");
        assert_eq!(
            plain_types("invalid type: string \"x\", expected struct RawPart"),
            "invalid type: string \"x\", expected a mapping"
        );
        assert_eq!(
            plain_types("data did not match any variant of untagged enum RawInertia"),
            "expected [Ixx, Iyy, Izz] or a 3x3 matrix"
        );
    }

    #[test]
    fn a_file_never_read_has_no_line_and_column() {
        let e = load_scenario(Path::new("no/such/file.yaml")).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("no/such/file.yaml: cannot read: "),
            "{e}"
        );
    }
}
