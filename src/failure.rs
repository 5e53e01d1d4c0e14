//! How a command fails: the error and the process exit status it maps to.

/// The process exit status of every command, as `canopy --help` lists them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum ExitStatus {
    /// The command did what was asked.
    Success = 0,
    /// The simulation failed (numerical failure, a limit reached).
    SimulationFailed = 1,
    /// Bad input: an unreadable or invalid scenario, dispersion file or campaign, bad arguments.
    BadInput = 2,
    /// An output could not be written.
    OutputNotWritten = 3,
    /// A campaign requirement failed.
    RequirementFailed = 4,
    /// A campaign finished, every run recorded, but some runs failed (`run`, `merge`): a gate
    /// on the exit status cannot pass on a campaign of failures.
    RunsFailed = 5,
}

impl ExitStatus {
    /// The `after_help` line of `canopy --help`.
    pub(crate) const HELP: &'static str = "Exit codes: 0 success, 1 simulation failed, 2 bad input or arguments, 3 output not written, 4 a campaign requirement failed, 5 a campaign finished with failed runs.";
}

impl From<ExitStatus> for std::process::ExitCode {
    fn from(s: ExitStatus) -> Self {
        std::process::ExitCode::from(s as u8)
    }
}

/// An error with the exit status it maps to.
pub(crate) struct Failure {
    pub(crate) code: ExitStatus,
    pub(crate) error: anyhow::Error,
}

/// Bad input (exit 2).
pub(crate) fn input(e: impl Into<anyhow::Error>) -> Failure {
    Failure {
        code: ExitStatus::BadInput,
        error: e.into(),
    }
}

/// An output that could not be written (exit 3).
pub(crate) fn output(e: impl Into<anyhow::Error>) -> Failure {
    Failure {
        code: ExitStatus::OutputNotWritten,
        error: e.into(),
    }
}

/// A requirement that failed (exit 4).
pub(crate) fn requirement_failure(e: anyhow::Error) -> Failure {
    Failure {
        code: ExitStatus::RequirementFailed,
        error: e,
    }
}

/// A campaign that finished with failed runs (exit 5).
pub(crate) fn runs_failed(e: anyhow::Error) -> Failure {
    Failure {
        code: ExitStatus::RunsFailed,
        error: e,
    }
}

/// A default input file that cannot be read: say that it was a default, that it is relative to
/// the working directory, and how to name one.
pub(crate) fn default_unreadable(
    what: &str,
    default: &str,
    how: &str,
    e: canopy_config::ConfigError,
) -> Failure {
    let cwd = std::env::current_dir()
        .map(|d| d.display().to_string())
        .unwrap_or_else(|_| "?".into());
    input(anyhow::anyhow!(
        "{e}\n(no {what} was given, so the default {default} was used; it is relative to the working directory, {cwd}: run from the repository root, or {how})"
    ))
}
