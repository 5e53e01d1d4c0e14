//! Validation of the simulator against analytic solutions. Each module states its reference
//! solution and tolerance.

mod apparent_mass;
mod common;
mod convergence;
mod deployed_inertia;
mod determinism;
mod entry;
mod guidance;
mod momentum;
mod line_stretch;
mod node;
mod orbit;
mod recontact;
mod rigid_body;
mod separation;
mod snatch;
mod split;
mod terminal;
