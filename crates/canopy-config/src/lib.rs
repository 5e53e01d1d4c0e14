//! canopy-config: scenario files (YAML) into validated [`canopy_sim::Scenario`]s.
//!
//! Parsing goes through serde into the raw structs of [`raw`], then into domain types in one
//! place ([`convert`]); unknown fields are errors, and every error names the file, line,
//! column and field path (`scenarios/x.yaml:41:9: lines.riser.stiffness_n_per_m: must be > 0,
//! got -5`). Locations of checks made after deserialisation come from [`index::PathIndex`].

pub mod convert;
pub mod csv;
pub mod index;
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
    /// Line, 1-based (0 when the file could not be read at all).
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
        write!(f, "{}:{}:{}: ", self.file.display(), self.line, self.column)?;
        if !self.path.is_empty() {
            write!(f, "{}: ", self.path)?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for ConfigError {}

/// Reads and converts a scenario file; CSV tables it names are read relative to its folder.
pub fn load_scenario(path: &Path) -> Result<LoadedScenario, ConfigError> {
    let text = read_text(path)?;
    convert::parse_scenario(&text, path)
}

/// A serde YAML error as a located [`ConfigError`] in `file` (serde's own trailing
/// " at line L column C" dropped, since the location leads the message).
pub fn yaml_error(file: &Path, e: serde_yaml::Error) -> ConfigError {
    let (line, column) = e.location().map(|l| (l.line(), l.column())).unwrap_or((1, 1));
    let mut message = e.to_string();
    if let Some(i) = message.rfind(" at line ") {
        message.truncate(i);
    }
    ConfigError { file: file.to_path_buf(), line, column, path: String::new(), message }
}

/// A YAML syntax error found while indexing `file`, as a located [`ConfigError`].
pub fn syntax_error(file: &Path, e: index::IndexError) -> ConfigError {
    ConfigError { file: file.to_path_buf(), line: e.line, column: e.col, path: String::new(), message: format!("YAML syntax: {}", e.message) }
}

/// Reads a scenario file once, for building many dispersed variants of it.
pub fn load_source(path: &Path) -> Result<ScenarioSource, ConfigError> {
    let text = read_text(path)?;
    ScenarioSource::new(&text, path)
}

/// Reads a text file with the size and encoding checks every input gets.
pub fn read_text(path: &Path) -> Result<String, ConfigError> {
    let fail = |message: String| ConfigError { file: path.to_path_buf(), line: 0, column: 0, path: String::new(), message };
    let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(fail(format!("file is {} bytes, more than the {} accepted", meta.len(), MAX_FILE_BYTES)));
    }
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    String::from_utf8(bytes).map_err(|e| {
        let upto = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = upto.iter().filter(|b| **b == b'\n').count() + 1;
        let col = upto.iter().rev().take_while(|b| **b != b'\n').count() + 1;
        ConfigError { file: path.to_path_buf(), line, column: col, path: String::new(), message: "not valid UTF-8 text".into() }
    })
}
