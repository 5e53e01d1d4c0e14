//! canopy-report: a campaign's summary table turned into the report an EDL team reviews.
//!
//! [`build`] computes every statistic into a [`Report`] (recontact probabilities with exact
//! binomial bounds, load percentiles and margins, deployment conditions against the
//! qualification box, touchdown ellipses, rank-correlation sensitivities, convergence with N).
//! [`write`] draws the figures and writes, into one directory: `index.html` (self-contained:
//! inline styles, figures embedded, no scripts, no network), `summary.md` (the same tables),
//! `report.json` (the statistics) and `figures/*.png|svg`.

mod analyse;
mod figures;
pub mod model;
mod render;
mod source;
pub mod trade;

pub use model::Report;
pub use source::Source;

use canopy_summary::{ReportSettings, Requirement};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A failure to write a report.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A file could not be written.
    #[error("{path}: {message}")]
    Io {
        /// File or directory.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] canopy_plot::PlotError),
    /// A column could not be read from the campaign's part files (the message names the file).
    #[error(transparent)]
    Read(#[from] canopy_summary::SummaryError),
}

/// What a report is made from.
#[derive(Clone, Debug)]
pub struct Input<'a> {
    /// The summary table (any subset of a campaign's runs): in memory, or a campaign's part
    /// files read a column at a time.
    pub table: Source<'a>,
    /// The campaign's provenance metadata (Parquet key-value pairs).
    pub metadata: &'a [(String, String)],
    /// Part files the table came from.
    pub parts: usize,
    /// The campaign directory as the user named it (for replay commands).
    pub campaign_dir: String,
    /// How to invoke canopy in the replay commands the report prints (`canopy` when it is on
    /// PATH, or the path it was run by, e.g. `./target/release/canopy`).
    pub command: String,
    /// The scenario's requirements (empty if it states none or is unavailable).
    pub requirements: Vec<Requirement>,
    /// The scenario's report settings.
    pub settings: ReportSettings,
    /// Notes for the header.
    pub notes: Vec<String>,
    /// When the campaign finished, if known.
    pub finished_utc: Option<String>,
    /// When this report is written.
    pub generated_utc: String,
    /// Version of the program writing the report.
    pub report_version: String,
    /// A subset-simulation campaign's estimate from its manifest: the report then computes its
    /// ordinary statistics from level 0 (the one unbiased sample) and adds the subset section.
    pub subset: Option<model::SubsetEstimate>,
}

/// Computes the report's statistics (no figures yet).
pub fn build(input: &Input) -> Result<Report, ReportError> {
    analyse::build(input, analyse::Limits::default())
}

/// Builds the report and writes every file of it into `dir` (created if missing). Callers that
/// must never leave a half-written report write into a temporary directory and rename it.
pub fn write(input: &Input, dir: &Path) -> Result<Report, ReportError> {
    let io = |path: &Path, e: std::io::Error| ReportError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let figures = dir.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| io(&figures, e))?;
    let mut report = build(input)?;
    // a subset campaign's figures are of level 0, as its statistics are
    let level0 = match &input.subset {
        Some(_) => analyse::level_zero(input)?,
        None => None,
    };
    figures::draw(&mut report, input, level0, &figures)?;
    let doc = render::document(&report);
    let html = render::html(&doc, &figures).map_err(|e| io(&figures, e))?;
    let files = [("index.html", html), ("summary.md", render::markdown(&doc))];
    for (name, text) in files {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| io(&p, e))?;
    }
    // streamed to the file: a 10^6-run report.json is ~170 MB (every run outside an envelope
    // is listed), which need not be held as one string as well
    let p = dir.join("report.json");
    let json = || -> std::io::Result<()> {
        use std::io::Write;
        let mut f = std::io::BufWriter::new(std::fs::File::create(&p)?);
        serde_json::to_writer_pretty(&mut f, &report).map_err(std::io::Error::other)?;
        f.write_all(b"\n")?;
        f.flush()
    };
    json().map_err(|e| io(&p, e))?;
    Ok(report)
}
