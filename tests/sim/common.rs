//! Builders shared by the validation cases.

use canopy_sim::aero::{AeroModel, RigidAero};
use canopy_sim::atmosphere::{Atmosphere, AtmosphereModel};
use canopy_sim::planet::Planet;
use canopy_sim::table::{Table1, Table2};
use canopy_sim::*;

/// An airless atmosphere (density zero everywhere).
pub fn vacuum() -> Atmosphere {
    Atmosphere::from_model(AtmosphereModel::Constant {
        density_kgpm3: 0.0,
        speed_of_sound_mps: 300.0,
    })
}

/// A flat planet with the given gravity, no air, and the ground far below so nothing lands.
pub fn flat_vacuum(g: f64) -> Scenario {
    let mut p = Planet::flat(g);
    p.ground_altitude_m = -1e12;
    Scenario::new("test", p, vacuum())
}

/// A part with centre of mass `cm` and diagonal inertia.
pub fn part(name: &str, mass_kg: f64, cm: Vec3, inertia_diag: [f64; 3]) -> Part {
    Part {
        name: name.into(),
        mass_kg,
        cm_m: cm,
        inertia_kg_m2: Mat3::from_diagonal(&Vec3::from(inertia_diag)),
        deployed_inertia_kg_m2: None,
    }
}

/// A free body with the given parts and initial state of its structural origin.
pub fn body(name: &str, parts: Vec<PartId>, dof: Dof, initial: Option<BodyState>) -> BodySpec {
    BodySpec {
        name: name.into(),
        parts,
        dof,
        aero: None,
        bounding_radius_m: 0.0,
        shape: None,
        touchdown_height_m: 0.0,
        initial,
        controller: None,
        propulsion: None,
    }
}

/// State at `r` with velocity `v`, level attitude and rates `w`.
pub fn state(r: [f64; 3], v: [f64; 3], w: [f64; 3]) -> BodyState {
    BodyState {
        position_m: Vec3::from(r),
        velocity_mps: Vec3::from(v),
        attitude: Quat::IDENTITY,
        rate_radps: Vec3::from(w),
    }
}

/// Adaptive Dormand-Prince settings.
pub fn dopri(rtol: f64, atol: f64, max_step_s: f64) -> Method {
    Method::DormandPrince(Adaptive {
        rtol,
        atol,
        initial_step_s: 1e-3,
        min_step_s: 1e-12,
        max_step_s,
    })
}

/// Constant axial-force-only rigid aerodynamics (a ballistic body).
pub fn ballistic(ca: f64, area_m2: f64) -> AeroModel {
    AeroModel::Rigid(RigidAero {
        reference_area_m2: area_m2,
        reference_length_m: 1.0,
        moment_reference_m: Vec3::zeros(),
        ca: Table2::constant(ca),
        cn: Table2::constant(0.0),
        cm: Table2::constant(0.0),
        cmq: Table1::constant(0.0),
    })
}

/// Runs `sim` until `t_s` (or its end), stepping internally.
pub fn run_until(sim: &mut Simulation, t_s: f64) {
    while sim.time_s() < t_s {
        if let StopReason::End(_) = sim.advance().expect("run failed") {
            break;
        }
    }
}

/// Relative difference |a - b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
