//! Campaign reports: the statistics against published values and synthetic tables with known
//! answers, and `canopy report` on real campaigns.

mod cli;
mod limits;
mod stats;
mod synthetic;
