//! RK4(3): the classical fourth-order Runge-Kutta method with error control by an embedded
//! third-order solution built on the next step's first stage (FSAL).
//!
//! Why it is here: where a lightly damped stiff mode (a chute bouncing on its riser, 30 rad/s
//! at a damping ratio of about 0.2) holds an explicit method's step to its stability boundary,
//! what a step costs is its right-hand sides. Along that mode's ray the classical method's
//! region reaches `h |λ| = 2.95`, Dormand-Prince's 2.94 (Hairer & Wanner, *Solving ODEs II*,
//! §IV.2, for both stability polynomials; `examples/stiff_modes.rs` finds the boundary): the same
//! step, for four new right-hand sides instead of six. Where accuracy holds this method's step
//! (an entry, a snatch), Dormand-Prince's fifth order takes longer steps, and on the negative
//! real axis its region reaches further (3.3 against 2.79), so a scenario switches between
//! the two by `set_integrator` (`docs/scenario-format.md#choosing-the-integrator`).

use super::{OdeSystem, Solver};

/// The error estimate of one component, `y_out - ŷ`, from its last two stages.
fn estimate(h: f64, k4: f64, k5: f64) -> f64 {
    h / 6.0 * (k4 - k5)
}

impl Solver {
    /// RK4(3) stages: the classical fourth-order method (its weights `b = (1, 2, 2, 1) / 6`),
    /// then `k5 = f(t + h, y_out)`, which is the next step's first stage (FSAL). The embedded
    /// solution takes `k5` in place of `k4`, `b̂ = (1, 2, 2, 0, 1) / 6`; it is third order,
    /// since with `k5` standing at `c = 1` on the row `b` every third-order condition
    /// (`Σ b̂ = 1`, `Σ b̂ c = 1/2`, `Σ b̂ c² = 1/3`, `Σ b̂ a c = 1/6`) holds for
    /// `b̂ = b + γ (0, 0, 0, -1, 1)` whatever `γ` (Hairer, Nørsett & Wanner, *Solving ODEs I*,
    /// §II.2 and §II.4); `γ = 1/6` is the one that swaps the two stages. The error estimate is
    /// `y_out - ŷ = h (k4 - k5) / 6`; the fourth-order solution is propagated (local
    /// extrapolation). Returns the scaled error norm over the live components; the error
    /// vector is left in `self.tmp`.
    pub(super) fn rk43<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f0: &[f64],
        h: f64,
        y_out: &mut [f64],
    ) -> f64 {
        let [_, k2, k3, k4, _, _, k5] = &mut self.k;
        let tmp = &mut self.tmp;
        let runs = &self.live_runs;
        tmp.copy_from_slice(y);
        y_out.copy_from_slice(y);
        live_stage!(runs, y, f0, tmp, |i, y, f0| y[i] + 0.5 * h * f0[i]);
        sys.rhs(t + 0.5 * h, tmp, k2);
        live_stage!(runs, y, f0, tmp, |i, y, f0, k2| y[i] + 0.5 * h * k2[i]);
        sys.rhs(t + 0.5 * h, tmp, k3);
        live_stage!(runs, y, f0, tmp, |i, y, f0, k3| y[i] + h * k3[i]);
        sys.rhs(t + h, tmp, k4);
        live_stage!(runs, y, f0, y_out, |i, y, f0, k2, k3, k4| y[i]
            + h / 6.0 * (f0[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
        sys.rhs(t + h, y_out, k5);
        self.stats.rhs_evals += 4;
        for &(a, b) in runs {
            for i in a..b {
                tmp[i] = estimate(h, k4[i], k5[i]);
            }
        }
        self.scaled_norm(&self.tmp, y, y_out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Adaptive, Method, OdeSystem, Solver};
    use super::estimate;

    /// `z' = λ z` for complex `λ = re + i im`, as two real components.
    struct Complex {
        re: f64,
        im: f64,
        calls: usize,
    }
    impl OdeSystem for Complex {
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            self.calls += 1;
            dy[0] = self.re * y[0] - self.im * y[1];
            dy[1] = self.im * y[0] + self.re * y[1];
        }
    }

    /// RK4(3) held to one step of `h` (tolerances so loose that it is accepted).
    fn one_step_solver(h: f64) -> Solver {
        Solver::new(
            Method::Rk43(Adaptive {
                rtol: 1e3,
                atol: 1e3,
                initial_step_s: h,
                min_step_s: 1e-12,
                max_step_s: h,
            }),
            2,
        )
    }

    /// One accepted step of `h` from `z = 1`: the new state, the error estimate's components
    /// (the stages the solver kept), the right-hand sides it took, and `f` at its end.
    fn step(re: f64, im: f64, h: f64) -> ([f64; 2], [f64; 2], usize, [f64; 2]) {
        let mut sys = Complex { re, im, calls: 0 };
        let mut solver = one_step_solver(h);
        let y0 = [1.0, 0.0];
        let mut f0 = [0.0; 2];
        sys.rhs(0.0, &y0, &mut f0);
        sys.calls = 0;
        let (mut y1, mut f1) = ([0.0; 2], [0.0; 2]);
        let taken = solver
            .step(&mut sys, 0.0, &y0, &f0, 10.0, &mut y1, &mut f1)
            .unwrap();
        assert_eq!(taken, h);
        let [_, _, _, k4, _, _, k5] = &solver.k;
        let error = [estimate(h, k4[0], k5[0]), estimate(h, k4[1], k5[1])];
        (y1, error, sys.calls, f1)
    }

    #[test]
    fn one_step_amplifies_by_the_classical_fourth_order_polynomial() {
        // R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, at a point on the ray of a lightly damped
        // mode (damping ratio 0.175) just inside the boundary
        let (re, im, h) = (-0.175 * 30.8, 0.9846 * 30.8, 0.09);
        let (y1, _, calls, f1) = step(re, im, h);
        let (zr, zi) = (re * h, im * h);
        let mut term = (1.0, 0.0);
        let mut sum = term;
        for k in 1..=4 {
            term = (
                (term.0 * zr - term.1 * zi) / k as f64,
                (term.0 * zi + term.1 * zr) / k as f64,
            );
            sum = (sum.0 + term.0, sum.1 + term.1);
        }
        assert!((y1[0] - sum.0).abs() < 1e-14 && (y1[1] - sum.1).abs() < 1e-14);
        assert!(
            (sum.0 * sum.0 + sum.1 * sum.1).sqrt() < 1.0,
            "inside the region"
        );
        // four right-hand sides, the last at the new state (first same as last)
        assert_eq!(calls, 4);
        let expected = [re * y1[0] - im * y1[1], im * y1[0] + re * y1[1]];
        assert_eq!(f1, expected);
    }

    #[test]
    fn the_step_is_fourth_order_and_its_error_estimate_third() {
        let (re, im) = (-0.3, 2.0);
        let exact = |h: f64| {
            let m = (re * h).exp();
            [m * (im * h).cos(), m * (im * h).sin()]
        };
        let errors = |h: f64| {
            let (y1, error, _, _) = step(re, im, h);
            let e = exact(h);
            ((y1[0] - e[0]).hypot(y1[1] - e[1]), error[0].hypot(error[1]))
        };
        let (local_1, estimate_1) = errors(0.1);
        let (local_2, estimate_2) = errors(0.05);
        // a fourth-order step errs by O(h^5): halving h divides it by ~32; the third-order
        // embedded solution by O(h^4): ~16
        let local_ratio = local_1 / local_2;
        let estimate_ratio = estimate_1 / estimate_2;
        assert!(
            (28.0..36.0).contains(&local_ratio),
            "local error ratio {local_ratio}"
        );
        assert!(
            (14.0..18.0).contains(&estimate_ratio),
            "estimate ratio {estimate_ratio}"
        );
        // the estimate bounds the propagated solution's error (local extrapolation)
        assert!(estimate_1 > local_1);
    }

    #[test]
    fn error_control_holds_the_tolerance_on_a_spiral() {
        // over 20 s of a decaying rotation, the global error falls with the tolerance, at
        // about the fourth root's pace in steps
        let run = |tol: f64| {
            let mut sys = Complex {
                re: -0.1,
                im: 1.0,
                calls: 0,
            };
            let mut solver = Solver::new(
                Method::Rk43(Adaptive {
                    rtol: tol,
                    atol: tol,
                    initial_step_s: 1e-3,
                    min_step_s: 1e-12,
                    max_step_s: 5.0,
                }),
                2,
            );
            let (mut t, mut y, mut f) = (0.0, [1.0, 0.0], [0.0; 2]);
            sys.rhs(t, &y, &mut f);
            while t < 20.0 {
                let (mut y1, mut f1) = ([0.0; 2], [0.0; 2]);
                t += solver
                    .step(&mut sys, t, &y, &f, 20.0, &mut y1, &mut f1)
                    .unwrap();
                (y, f) = (y1, f1);
            }
            let m = (-0.1f64 * 20.0).exp();
            let e = (y[0] - m * 20f64.cos()).hypot(y[1] - m * 20f64.sin());
            (e, solver.stats.accepted)
        };
        let (e6, n6) = run(1e-6);
        let (e8, n8) = run(1e-8);
        assert!(e6 < 1e-4 && e8 < 1e-6, "{e6:e} {e8:e}");
        assert!(e8 < e6 / 10.0, "{e6:e} {e8:e}");
        // 100x tighter: about 100^(1/4) = 3.2x the steps
        let more = n8 as f64 / n6 as f64;
        assert!((2.5..4.5).contains(&more), "{n6} -> {n8} steps");
    }
}
