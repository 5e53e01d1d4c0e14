//! Case 7: convergence. References: the Kepler solution of `orbit`. RK4's global error must fall
//! as h^4 (halving h divides it by 16; accepted 12 to 20), and Dormand-Prince's as h^5 on fixed
//! steps (ratio 32; accepted 24 to 40); the adaptive integrator's global error must fall with
//! its tolerance and stay within 1000 x rtol x orbit radius per orbit.

use super::common::*;
use super::orbit::orbit_error;
use canopy_sim::integrator::{OdeSystem, Solver};
use canopy_sim::*;

#[test]
fn rk4_error_falls_at_fourth_order() {
    let e1 = orbit_error(Method::Rk4 { step_s: 40.0 }, 0.5);
    let e2 = orbit_error(Method::Rk4 { step_s: 20.0 }, 0.5);
    let e3 = orbit_error(Method::Rk4 { step_s: 10.0 }, 0.5);
    for (a, b) in [(e1, e2), (e2, e3)] {
        let ratio = a / b;
        assert!(
            (12.0..20.0).contains(&ratio),
            "RK4 error ratio {ratio} ({a} -> {b})"
        );
    }
}

struct Oscillator;
impl OdeSystem for Oscillator {
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }
}

fn dopri_fixed_error(h: f64) -> f64 {
    let m = Method::DormandPrince(Adaptive {
        rtol: 1.0,
        atol: 1.0,
        initial_step_s: h,
        min_step_s: h,
        max_step_s: h,
    });
    let mut s = Solver::new(m, 2);
    let (mut t, mut y, mut f) = (0.0, vec![1.0, 0.0], vec![0.0, -1.0]);
    let (mut y1, mut f1) = (vec![0.0; 2], vec![0.0; 2]);
    let mut sys = Oscillator;
    let n = (10.0 / h).round() as usize;
    for _ in 0..n {
        // a loose tolerance accepts every step; the step cap holds it at h
        let taken = s
            .step(&mut sys, t, &y, &f, t + h, &mut y1, &mut f1)
            .unwrap();
        t += taken;
        std::mem::swap(&mut y, &mut y1);
        std::mem::swap(&mut f, &mut f1);
    }
    ((y[0] - t.cos()).powi(2) + (y[1] + t.sin()).powi(2)).sqrt()
}

#[test]
fn dormand_prince_error_falls_at_fifth_order() {
    let (e1, e2, e3) = (
        dopri_fixed_error(0.2),
        dopri_fixed_error(0.1),
        dopri_fixed_error(0.05),
    );
    for (a, b) in [(e1, e2), (e2, e3)] {
        let ratio = a / b;
        assert!(
            (24.0..40.0).contains(&ratio),
            "DP5 error ratio {ratio} ({a} -> {b})"
        );
    }
}

#[test]
fn adaptive_integrator_meets_its_tolerance() {
    let radius = 4.3e6;
    let mut last = f64::INFINITY;
    for rtol in [1e-7, 1e-9, 1e-11] {
        let err = orbit_error(dopri(rtol, rtol * 1e3, 600.0), 1.0);
        assert!(err < 1000.0 * rtol * radius, "rtol {rtol}: error {err} m");
        assert!(err < last, "error must fall as the tolerance tightens");
        last = err;
    }
}
