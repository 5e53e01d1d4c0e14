//! canopy: Monte Carlo dispersion analysis for multibody parachute flight.
//!
//! The exit status of every command is a [`failure::ExitStatus`]: 0 success; 1 the simulation
//! failed (numerical failure, limits); 2 bad input (unreadable or invalid scenario, bad
//! arguments; a campaign whose first batch fails in every run for one input reason); 3 output
//! could not be written; 4 a campaign requirement failed; 5 a campaign finished with failed runs.

/// `println!` that ignores a closed stdout (`canopy ... | head` must not panic).
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

/// `print!` of a block of text, ignoring a closed stdout.
macro_rules! say_block {
    ($text:expr) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), "{}", $text);
    }};
}

mod build_identity;
mod cli;
mod commands;
mod failure;
mod figures;
mod inputs;
mod outputs;
mod progress;
mod provenance;
mod shell;
mod summary;

use clap::Parser;
use failure::ExitStatus;
use std::process::ExitCode;

/// The scenario `canopy sim` runs when none is named.
const DEFAULT_SCENARIO: &str = "scenarios/mars-smart-lander.yaml";
/// The dispersion file `canopy run` uses when none is named.
const DEFAULT_DISPERSIONS: &str = "dispersions/mars-smart-lander.yaml";

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitStatus::BadInput
            } else {
                ExitStatus::Success
            }
            .into();
        }
    };
    match cli::execute(cli) {
        Ok(()) => ExitStatus::Success.into(),
        Err(f) => {
            eprintln!("error: {:#}", f.error);
            f.code.into()
        }
    }
}
