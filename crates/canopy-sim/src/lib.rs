//! canopy-sim: a deterministic 6DOF multibody simulator for parachute flight.
//!
//! The design follows the POST II multibody parachute model of Queen & Raiszadeh
//! (AIAA 2002-4617): rigid 6DOF bodies (entry vehicle, parachutes, jettisoned parts) and 3DOF
//! point masses, joined by massless tension-only spring-damper lines, flown through mortar
//! ejection, line stretch, inflation, staging and separation.
//!
//! The crate does no I/O and starts no threads: a [`Scenario`] goes in, a [`RunOutput`] comes
//! out, and the same scenario gives the same bits. Modules:
//! - [`planet`]: rotating oblate (J2) Mars or a flat planet; geodetic and NED frames.
//! - [`atmosphere`]: tabulated, exponential and constant models; wind; dispersion hooks.
//! - [`aero`]: entry-vehicle coefficient tables and parachute drag with inflation.
//! - [`geometry`]: recontact shapes and the distance between them.
//! - [`line`]: tension-only spring-damper laws; [`node`]: massless swivels placed by force
//!   balance.
//! - [`control`]: phase-plane attitude controller, bank command, terminal-descent thrust.
//! - [`integrator`]: Dormand-Prince 5(4) and RK4.
//! - [`scenario`]: the validated description of a case.
//! - [`sim`]: one run: state layout, equations of motion, events and actions, observers,
//!   history, failure reasons.
//!
//! Dependencies run one way: the physics modules (`planet`, `atmosphere`, `aero`, `line`,
//! `control`, `integrator`) know nothing of scenarios; `scenario` gathers their specs;
//! `node` and `sim` read scenarios.

pub mod aero;
pub mod atmosphere;
pub mod control;
pub mod geometry;
pub mod integrator;
pub mod line;
pub mod math;
pub mod node;
pub mod output;
pub mod planet;
pub mod scenario;
pub mod sim;
pub mod table;

pub use control::{ControllerSpec, TerminalDescentSpec};
pub use integrator::{AbsoluteTolerances, Adaptive, Method};
pub use math::{Mat3, Quat, Vec3};
pub use output::*;
pub use scenario::*;
pub use sim::{
    SimError, Simulation, StopReason, build_reference, initial_mass_properties, recontact_pairs,
    record_reference,
};
