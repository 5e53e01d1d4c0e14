//! One module per subcommand.

pub mod check;
pub mod merge;
pub mod replay;
pub mod report;
pub mod run;
pub mod sim;
pub mod slurm;
pub mod subset;
pub mod sweep;
