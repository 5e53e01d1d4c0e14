//! Phase-plane attitude control, three axes independent (after Calhoun & Queen, AIAA 2002-4504),
//! holding a commanded angle of attack, sideslip and bank relative to the air-relative velocity.

use crate::math::{Mat3, Quat, Vec3};
use crate::table::Table1;

/// Phase-plane attitude controller settings (Calhoun & Queen, AIAA 2002-4504: three axes
/// controlled independently). Per axis: inside the attitude deadband the commanded rate is zero;
/// outside, it is the rate that brakes to the deadband edge at the axis' available acceleration,
/// capped at the rate limit. The torque is the capacity times the rate error over the rate
/// deadband, saturated: a bang-bang law with a linear boundary layer, which keeps the
/// derivative continuous for the integrator.
///
/// The ideal braking curve `w = sqrt(2 a x)` (`x` the attitude error beyond the deadband) has
/// an infinite gain `dw/dx` at the deadband edge, which makes the equations of motion
/// non-Lipschitz there: every edge crossing collapsed the integrator step to a millisecond or
/// less (the nominal entry: 225 rejected steps). The curve used is
/// `w = 2 a x / sqrt(2 a x + w_db^2)`, `w_db` the rate deadband: it tends to the ideal one
/// (short of it by `w_db^2 / (2 sqrt(2 a x))`), and its gain at the edge is `2 a / w_db`,
/// the gain the rate deadband already gives the torque (assumption: the linear band stands in
/// for bang-bang firing on that rate scale, so the curve is blurred on that scale too; see
/// docs/physics-reference.md#phase-plane-braking-curve).
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerSpec {
    /// Attitude deadband per structural axis, rad.
    pub deadband_rad: Vec3,
    /// Rate limit per axis, rad/s.
    pub rate_limit_radps: Vec3,
    /// Rate deadband (boundary-layer width) per axis, rad/s.
    pub rate_deadband_radps: Vec3,
    /// Torque capacity per axis, N m.
    pub torque_nm: Vec3,
    /// Commanded total angle of attack in the pitch plane, rad.
    pub alpha_command_rad: f64,
    /// Commanded sideslip, rad.
    pub sideslip_command_rad: f64,
    /// Commanded bank angle (about the air-relative velocity, from lift-up) against time, rad.
    pub bank_command_rad: Table1,
    /// Whether the controller runs from the start.
    pub enabled: bool,
}

/// Commanded attitude (structural to inertial) for air-relative velocity `v_air_i` and local
/// down `down_i`, from the controller's α, β and bank schedule (see [`wind_attitude`]).
pub fn commanded_attitude(
    spec: &ControllerSpec,
    t_s: f64,
    v_air_i: &Vec3,
    down_i: &Vec3,
) -> Option<Quat> {
    wind_attitude(
        spec.alpha_command_rad,
        spec.sideslip_command_rad,
        spec.bank_command_rad.eval(t_s),
        v_air_i,
        down_i,
    )
}

impl ControllerSpec {
    /// The controller's commanded α and β as the body's axes in the wind frame
    /// ([`body_axes_in_wind`]).
    pub fn body_axes_in_wind(&self) -> Mat3 {
        body_axes_in_wind(self.alpha_command_rad, self.sideslip_command_rad)
    }
}

/// Attitude (structural to inertial) at angle of attack `alpha_rad`, sideslip `sideslip_rad`
/// and bank `bank_rad` about the air-relative velocity: the wind frame has `x` along the
/// velocity and `z` toward local down (lift-up at zero bank); bank turns it about the velocity,
/// then α and β tilt the body away from it. None if the velocity is zero or vertical.
pub fn wind_attitude(
    alpha_rad: f64,
    sideslip_rad: f64,
    bank_rad: f64,
    v_air_i: &Vec3,
    down_i: &Vec3,
) -> Option<Quat> {
    wind_attitude_from(
        &body_axes_in_wind(alpha_rad, sideslip_rad),
        bank_rad,
        v_air_i,
        down_i,
    )
}

/// The body's axes in the wind frame at angle of attack `alpha_rad` and sideslip
/// `sideslip_rad` (the transposed standard wind-to-body rotation): what [`wind_attitude_from`]
/// turns into the banked wind frame. A controller's commanded α and β are fixed, so a run
/// finds this once per controlled body, not at every evaluation.
pub fn body_axes_in_wind(alpha_rad: f64, sideslip_rad: f64) -> Mat3 {
    let (sa, ca) = alpha_rad.sin_cos();
    let (ss, cs) = sideslip_rad.sin_cos();
    // body components of wind-frame vectors (standard wind-to-body DCM)
    let c_bw = Mat3::new(ca * cs, -ca * ss, -sa, ss, cs, 0.0, sa * cs, -sa * ss, ca);
    c_bw.transpose()
}

/// [`wind_attitude`] with the body's axes in the wind frame given ([`body_axes_in_wind`]).
pub fn wind_attitude_from(
    body_in_wind: &Mat3,
    bank_rad: f64,
    v_air_i: &Vec3,
    down_i: &Vec3,
) -> Option<Quat> {
    let v = v_air_i.norm();
    if v <= 0.0 {
        return None;
    }
    let xw = v_air_i / v;
    let zp = down_i - xw * xw.dot(down_i);
    let zn = zp.norm();
    if zn < 1e-9 {
        return None;
    }
    let zw0 = zp / zn;
    let yw0 = zw0.cross(&xw);
    let (sb, cb) = bank_rad.sin_cos();
    let yw = yw0 * cb + zw0 * sb;
    let zw = -yw0 * sb + zw0 * cb;
    let w = Mat3::from_columns(&[xw, yw, zw]);
    Some(Quat::from_matrix(&(w * body_in_wind)))
}

/// Control torque in structural axes for attitude `q` and rate `omega_b`, given the principal
/// moments `inertia_diag` used to size each axis' braking curve.
pub fn torque(
    spec: &ControllerSpec,
    q: &Quat,
    q_cmd: &Quat,
    omega_b: &Vec3,
    inertia_diag: &Vec3,
) -> Vec3 {
    let err = q_cmd.conj().mul(q).rotation_vector();
    let mut tau = Vec3::zeros();
    for i in 0..3 {
        let cap = spec.torque_nm[i];
        if cap <= 0.0 {
            continue;
        }
        let e = err[i];
        let db = spec.deadband_rad[i];
        let accel = cap / inertia_diag[i].max(1e-12);
        let w_des = if e.abs() <= db {
            0.0
        } else {
            -e.signum()
                * braking_rate(accel, e.abs() - db, spec.rate_deadband_radps[i])
                    .min(spec.rate_limit_radps[i])
        };
        let s = ((omega_b[i] - w_des) / spec.rate_deadband_radps[i]).clamp(-1.0, 1.0);
        tau[i] = -cap * s;
    }
    tau
}

/// The rate commanded `beyond_rad` outside the deadband, braking at `accel_radps2`: the ideal
/// curve `sqrt(2 a x)` with its gain at the edge made finite on the rate deadband's scale
/// `rate_deadband_radps` (see [`ControllerSpec`]).
fn braking_rate(accel_radps2: f64, beyond_rad: f64, rate_deadband_radps: f64) -> f64 {
    let ideal_squared = 2.0 * accel_radps2 * beyond_rad;
    ideal_squared / (ideal_squared + rate_deadband_radps * rate_deadband_radps).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::Table1;

    fn spec() -> ControllerSpec {
        ControllerSpec {
            deadband_rad: Vec3::repeat(0.01),
            rate_limit_radps: Vec3::repeat(0.1),
            rate_deadband_radps: Vec3::repeat(0.005),
            torque_nm: Vec3::repeat(100.0),
            alpha_command_rad: 0.2,
            sideslip_command_rad: 0.0,
            bank_command_rad: Table1::constant(0.0),
            enabled: true,
        }
    }

    #[test]
    fn commanded_attitude_has_requested_alpha() {
        let v = Vec3::new(1000.0, 0.0, -200.0);
        let down = Vec3::new(0.0, 0.0, -1.0);
        let q = commanded_attitude(&spec(), 0.0, &v, &down).unwrap();
        let vb = q.to_matrix().transpose() * v;
        assert!((vb.z.atan2(vb.x) - 0.2).abs() < 1e-12);
        assert!(vb.y.abs() < 1e-9);
    }

    #[test]
    fn the_braking_curve_has_a_finite_gain_at_the_edge_and_tends_to_the_ideal_one() {
        let (a, w_db) = (0.25, 0.035);
        // at the edge: zero, with slope 2 a / w_db (the ideal curve's is infinite)
        assert_eq!(braking_rate(a, 0.0, w_db), 0.0);
        let x = 1e-9;
        let slope = braking_rate(a, x, w_db) / x;
        assert!((slope / (2.0 * a / w_db) - 1.0).abs() < 1e-6, "{slope}");
        // far out: short of sqrt(2 a x) by w_db^2 / (2 sqrt(2 a x)), to leading order
        for x in [0.05, 0.2, 1.0] {
            let ideal = (2.0 * a * x).sqrt();
            let shortfall = ideal - braking_rate(a, x, w_db);
            let predicted = w_db * w_db / (2.0 * ideal);
            assert!(shortfall > 0.0 && (shortfall / predicted - 1.0).abs() < 0.05);
        }
    }

    #[test]
    fn torque_opposes_error_and_rate() {
        let s = spec();
        let q_cmd = Quat::IDENTITY;
        let q = Quat::from_axis_angle(&Vec3::y(), 0.2);
        let t = torque(&s, &q, &q_cmd, &Vec3::zeros(), &Vec3::repeat(10.0));
        assert!(t.y < 0.0 && t.x == 0.0 && t.z == 0.0);
        let t = torque(
            &s,
            &q_cmd,
            &q_cmd,
            &Vec3::new(0.0, 0.0, 0.05),
            &Vec3::repeat(10.0),
        );
        assert!((t.z + 100.0).abs() < 1e-12);
    }
}
