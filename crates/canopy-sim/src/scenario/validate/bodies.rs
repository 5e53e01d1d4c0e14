//! Parts and bodies: masses and inertias, which body carries which part at the start, and each
//! body's shape, initial state, controller and propulsion.

use super::*;
use crate::math::is_positive_definite;

/// Every part: a positive mass, a finite centre of mass, a positive definite inertia.
pub(super) fn check_parts(sc: &Scenario) -> Result<(), ScenarioError> {
    for p in &sc.parts {
        let base = format!("parts.{}", p.name);
        positive(format!("{base}.mass_kg"), p.mass_kg)?;
        finite_vec(format!("{base}.cm_m"), &p.cm_m)?;
        let deployed = p.deployed_inertia_kg_m2.iter();
        for (field, i) in std::iter::once(("inertia_kg_m2", &p.inertia_kg_m2))
            .chain(deployed.map(|i| ("deployed_inertia_kg_m2", i)))
        {
            if !i.iter().all(|x| x.is_finite()) || !is_positive_definite(i) {
                return Err(err(
                    format!("{base}.{field}"),
                    "must be symmetric positive definite",
                ));
            }
        }
    }
    Ok(())
}

/// Every body, in order, then that at least one of them flies from the start.
pub(super) fn check_bodies(sc: &Scenario) -> Result<(), ScenarioError> {
    // which body carries each part at the start: no part may be on two
    let mut owner_at_start: Vec<Option<usize>> = vec![None; sc.parts.len()];
    for (bi, b) in sc.bodies.iter().enumerate() {
        check_body(sc, bi, b, &mut owner_at_start)?;
    }
    if !sc.bodies.iter().any(|b| b.initial.is_some()) {
        return Err(err(
            "bodies",
            "at least one body must have an initial state",
        ));
    }
    Ok(())
}

/// One body: its parts, sizes and aerodynamic model, then its initial state, controller and
/// propulsion.
fn check_body(
    sc: &Scenario,
    bi: usize,
    b: &BodySpec,
    owner_at_start: &mut [Option<usize>],
) -> Result<(), ScenarioError> {
    let np = sc.parts.len();
    let na = sc.aero_models.len();
    let base = format!("bodies.{}", b.name);
    if b.parts.is_empty() {
        return Err(err(
            format!("{base}.parts"),
            "a body needs at least one part",
        ));
    }
    for p in &b.parts {
        if p.0 >= np {
            return Err(err(
                format!("{base}.parts"),
                format!("unknown part index {}", p.0),
            ));
        }
        if b.initial.is_some() {
            if let Some(o) = owner_at_start[p.0] {
                return Err(err(
                    format!("{base}.parts"),
                    format!(
                        "part '{}' is already carried by '{}' at the start",
                        sc.parts[p.0].name, sc.bodies[o].name
                    ),
                ));
            }
            owner_at_start[p.0] = Some(bi);
        }
    }
    non_negative(format!("{base}.bounding_radius_m"), b.bounding_radius_m)?;
    if let Some(shape) = &b.shape {
        shape
            .check()
            .map_err(|(field, message)| err(format!("{base}.shape.{field}"), message))?;
    }
    non_negative(format!("{base}.touchdown_height_m"), b.touchdown_height_m)?;
    if let Some(a) = b.aero
        && a.0 >= na
    {
        return Err(err(format!("{base}.aero"), "unknown aerodynamic model"));
    }
    if let Some(s) = &b.initial {
        check_initial(&base, s)?;
    }
    if let Some(c) = &b.controller {
        check_controller(&base, b, c)?;
    }
    if let Some(p) = &b.propulsion {
        check_propulsion(&base, p)?;
    }
    Ok(())
}

/// A body's initial state: finite vectors and a unit attitude quaternion.
fn check_initial(base: &str, s: &BodyState) -> Result<(), ScenarioError> {
    finite_vec(format!("{base}.initial.position_m"), &s.position_m)?;
    finite_vec(format!("{base}.initial.velocity_mps"), &s.velocity_mps)?;
    finite_vec(format!("{base}.initial.rate_radps"), &s.rate_radps)?;
    let n = s.attitude.norm();
    if !(n.is_finite() && (n - 1.0).abs() < 1e-6) {
        return Err(err(
            format!("{base}.initial.attitude"),
            format!("must be a unit quaternion, norm {n}"),
        ));
    }
    Ok(())
}

/// A body's attitude controller: non-negative limits on every axis, positive rate deadbands,
/// and a body with an attitude to control.
fn check_controller(base: &str, b: &BodySpec, c: &ControllerSpec) -> Result<(), ScenarioError> {
    for (name, v) in [
        ("deadband_rad", c.deadband_rad),
        ("rate_limit_radps", c.rate_limit_radps),
        ("torque_nm", c.torque_nm),
    ] {
        if !v.iter().all(|x| *x >= 0.0 && x.is_finite()) {
            return Err(err(
                format!("{base}.controller.{name}"),
                "must be >= 0 on every axis",
            ));
        }
    }
    if !c
        .rate_deadband_radps
        .iter()
        .all(|x| *x > 0.0 && x.is_finite())
    {
        return Err(err(
            format!("{base}.controller.rate_deadband_radps"),
            "must be > 0 on every axis",
        ));
    }
    if b.dof == Dof::Three {
        return Err(err(
            format!("{base}.controller"),
            "a 3DOF body has no attitude to control",
        ));
    }
    Ok(())
}

/// A body's terminal-descent propulsion: every figure positive.
fn check_propulsion(base: &str, p: &TerminalDescentSpec) -> Result<(), ScenarioError> {
    positive(format!("{base}.propulsion.max_thrust_n"), p.max_thrust_n)?;
    positive(
        format!("{base}.propulsion.touchdown_speed_mps"),
        p.touchdown_speed_mps,
    )?;
    positive(
        format!("{base}.propulsion.braking_accel_mps2"),
        p.braking_accel_mps2,
    )?;
    positive(
        format!("{base}.propulsion.velocity_gain_per_s"),
        p.velocity_gain_per_s,
    )
}
