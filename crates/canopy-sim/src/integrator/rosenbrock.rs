//! Rosenbrock-W 3(2) step, ROS34PW2 of Rang & Angermann (BIT 45, 2005): four stages, L-stable,
//! stiffly accurate, and a W-method, so it keeps its third order with any approximation of the
//! Jacobian. That is what lets the step outrun the lines' stiff modes (Dormand-Prince is held
//! to `h |λ| < ~3.3` by them) while the Jacobian is a finite-difference one, kept over many
//! steps and refreshed only when a step fails or the system changes.
//!
//! Written in the transformed variables of Hairer & Wanner, *Solving ODEs II*, §IV.7 (7.25),
//! which need no Jacobian-vector products: with `W = I / (h γ) - J`,
//! `W u_i = f(t + α_i h, y + Σ a_ij u_j) + Σ (c_ij / h) u_j`, `y1 = y + Σ m_j u_j`, and the
//! error estimate `Σ e_j u_j`. `a = α Γ⁻¹`, `c = diag(Γ)⁻¹ - Γ⁻¹`, `m = b Γ⁻¹`,
//! `e = (b - b̂) Γ⁻¹` are computed from the published `α, Γ, b, b̂` (the test
//! `transformed_coefficients_come_from_the_published_tableau` recomputes them). The explicit
//! time dependence `∂f/∂t` is left out of `W`: a W-method's order holds for any `W`, and the
//! stiffness is in `y`.

use super::{OdeSystem, Solver};

/// Largest finite-difference perturbation of a component, in its SI unit.
const MAX_PERTURBATION: f64 = 1e-6;

/// Diagonal of Γ.
const GAMMA: f64 = 0.435_866_521_508_459;
const ALPHA2: f64 = 0.871_733_043_016_918;
const ALPHA3: f64 = 0.731_579_957_788_852_4;
const A21: f64 = 2.0;
const A31: f64 = 1.419_217_317_455_765_2;
const A32: f64 = -0.259_232_211_672_969_8;
const A41: f64 = 4.184_760_482_319_161;
const A42: f64 = -0.285_192_017_355_496;
const A43: f64 = 2.294_280_360_279_042;
const C21: f64 = -4.588_560_720_558_084;
const C31: f64 = -4.184_760_482_319_161;
const C32: f64 = 0.285_192_017_355_496;
const C41: f64 = -6.368_179_200_128_36;
const C42: f64 = -6.795_620_944_466_837;
const C43: f64 = 2.870_098_604_331_056;
// m = (A41, A42, A43, 1): the method is stiffly accurate, y1 = Y4 + u4.
const E1: f64 = 0.277_749_947_647_968_1;
const E2: f64 = -1.403_239_895_175_999_5;
const E3: f64 = 1.772_630_127_667_551;
const E4: f64 = 0.5;

impl Solver {
    /// The live components' Jacobian at `(t, y)` by forward differences from `f0 = f(t, y)`,
    /// one right-hand side per live component.
    fn compute_jacobian<S: OdeSystem>(&mut self, sys: &mut S, t: f64, y: &[f64], f0: &[f64]) {
        let jac = &mut self.jacobian;
        jac.non_finite = None;
        jac.set_structure(&self.live_runs, &self.kinematics);
        let n = jac.index.len();
        jac.matrix.clear();
        jac.matrix.resize(n * n, 0.0);
        let perturbed = &mut self.tmp;
        let column = &mut self.k[5];
        perturbed.copy_from_slice(y);
        for (c, &j) in jac.index.iter().enumerate() {
            // one error scale (atol + rtol |y|), at most 1e-6 in the component's SI unit:
            // 1e-6 m for a planet-centred position. The usual relative sqrt(ε) step would
            // move it 5 cm, and a loose atol (1e-3) 1 mm, enough to slacken a taut stiff riser
            // (it stretches millimetres), and the Jacobian of the other side of the kink is
            // the wrong one; a W-method needs no more accuracy from it than this. At least
            // 1000 ulps of the component, so its own rounding stays below 0.1 % of the step.
            let delta = (self.atol[j] + self.rtol[j] * y[j].abs())
                .min(MAX_PERTURBATION)
                .max(1e3 * f64::EPSILON * y[j].abs());
            perturbed[j] = y[j] + delta;
            let delta = perturbed[j] - y[j];
            sys.rhs(t, perturbed, column);
            perturbed[j] = y[j];
            for (r, &i) in jac.index.iter().enumerate() {
                let d = (column[i] - f0[i]) / delta;
                if !d.is_finite() && jac.non_finite.is_none() {
                    jac.non_finite = Some(j);
                }
                jac.matrix[r * n + c] = d;
            }
        }
        self.stats.rhs_evals += n;
        self.stats.jacobians += 1;
        jac.computed();
    }

    /// One ROS34PW2 step of `h` from `(t, y)`, `f0 = f(t, y)`, into `y_out`; returns the
    /// scaled error norm. The error vector is left in `self.tmp`. A singular `W` gives an
    /// infinite norm and `y_out = y`; a non-finite Jacobian a NaN norm, `y_out = y` with the
    /// component whose perturbation failed set to NaN, and `jacobian.non_finite` set.
    pub(super) fn rosenbrock<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f0: &[f64],
        h: f64,
        y_out: &mut [f64],
    ) -> f64 {
        if self.jacobian.due() {
            self.compute_jacobian(sys, t, y, f0);
        }
        if let Some(j) = self.jacobian.non_finite {
            y_out.copy_from_slice(y);
            y_out[j] = f64::NAN;
            return f64::NAN;
        }
        if !self.jacobian.factor(h, GAMMA) {
            y_out.copy_from_slice(y);
            return f64::INFINITY;
        }
        let runs = &self.live_runs;
        let [u1, u2, u3, u4, f, ..] = &mut self.k;
        let stage = &mut self.tmp;
        let jac = &mut self.jacobian;
        stage.copy_from_slice(y);
        // stage 1: W u1 = f0
        u1.copy_from_slice(f0);
        jac.solve(u1);
        // stage 2
        for &(a, b) in runs {
            for i in a..b {
                stage[i] = y[i] + A21 * u1[i];
            }
        }
        sys.rhs(t + ALPHA2 * h, stage, f);
        for &(a, b) in runs {
            for i in a..b {
                u2[i] = f[i] + C21 / h * u1[i];
            }
        }
        jac.solve(u2);
        // stage 3
        for &(a, b) in runs {
            for i in a..b {
                stage[i] = y[i] + A31 * u1[i] + A32 * u2[i];
            }
        }
        sys.rhs(t + ALPHA3 * h, stage, f);
        for &(a, b) in runs {
            for i in a..b {
                u3[i] = f[i] + (C31 * u1[i] + C32 * u2[i]) / h;
            }
        }
        jac.solve(u3);
        // stage 4, at the step's end
        for &(a, b) in runs {
            for i in a..b {
                stage[i] = y[i] + A41 * u1[i] + A42 * u2[i] + A43 * u3[i];
            }
        }
        sys.rhs(t + h, stage, f);
        for &(a, b) in runs {
            for i in a..b {
                u4[i] = f[i] + (C41 * u1[i] + C42 * u2[i] + C43 * u3[i]) / h;
            }
        }
        jac.solve(u4);
        self.stats.rhs_evals += 3;
        y_out.copy_from_slice(y);
        for &(a, b) in runs {
            for i in a..b {
                y_out[i] = stage[i] + u4[i];
                stage[i] = E1 * u1[i] + E2 * u2[i] + E3 * u3[i] + E4 * u4[i];
            }
        }
        self.scaled_norm(&self.tmp, y, y_out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Adaptive, Method, OdeSystem, Solver};
    use super::*;
    use nalgebra::{Matrix4, RowVector4};

    #[test]
    #[allow(clippy::excessive_precision)] // the digits as published
    fn transformed_coefficients_come_from_the_published_tableau() {
        // Rang & Angermann (2005), ROS34PW2: α (strictly lower), Γ (lower, diagonal γ), b, b̂
        let g = GAMMA;
        #[rustfmt::skip]
        let alpha = Matrix4::new(
            0.0, 0.0, 0.0, 0.0,
            0.871_733_043_016_918_01, 0.0, 0.0, 0.0,
            0.844_570_600_153_694_23, -0.112_990_642_364_841_85, 0.0, 0.0,
            0.0, 0.0, 1.0, 0.0,
        );
        #[rustfmt::skip]
        let gamma = Matrix4::new(
            g, 0.0, 0.0, 0.0,
            -0.871_733_043_016_918_01, g, 0.0, 0.0,
            -0.903_380_570_130_440_82, 0.054_180_672_388_095_326, g, 0.0,
            0.242_123_807_060_953_46, -1.223_250_583_904_514_7, 0.545_260_255_335_102_14, g,
        );
        let b = RowVector4::new(
            0.242_123_807_060_953_46,
            -1.223_250_583_904_514_7,
            1.545_260_255_335_102,
            g,
        );
        let b_hat = RowVector4::new(
            0.378_109_031_458_193_69,
            -0.096_042_292_212_423_178,
            0.5,
            0.217_933_260_754_229_5,
        );
        let gi = gamma.try_inverse().unwrap();
        let a = alpha * gi;
        let c = Matrix4::from_diagonal_element(1.0 / g) - gi;
        let m = b * gi;
        let e = (b - b_hat) * gi;
        let close = |x: f64, y: f64| (x - y).abs() < 1e-13 * x.abs().max(1.0);
        for (got, want) in [
            (a[(1, 0)], A21),
            (a[(2, 0)], A31),
            (a[(2, 1)], A32),
            (a[(3, 0)], A41),
            (a[(3, 1)], A42),
            (a[(3, 2)], A43),
            (c[(1, 0)], C21),
            (c[(2, 0)], C31),
            (c[(2, 1)], C32),
            (c[(3, 0)], C41),
            (c[(3, 1)], C42),
            (c[(3, 2)], C43),
            // stiffly accurate: m is the last row of a, then 1
            (m[0], A41),
            (m[1], A42),
            (m[2], A43),
            (m[3], 1.0),
            (e[0], E1),
            (e[1], E2),
            (e[2], E3),
            (e[3], E4),
            (alpha.row(1).sum(), ALPHA2),
            (alpha.row(2).sum(), ALPHA3),
            (alpha.row(3).sum(), 1.0),
        ] {
            assert!(close(got, want), "{got:e} vs {want:e}");
        }
    }

    /// A stiff spring-damper (`ω` rad/s, ζ = 0.2) dragged slowly: `x'' = -ω² (x - sin t) - 2ζω x'`.
    /// Past its transient, `x` follows `sin t` with a lag of order `2ζ/ω`.
    struct StiffSpring {
        omega: f64,
    }
    impl OdeSystem for StiffSpring {
        fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
            let w = self.omega;
            dy[0] = y[1];
            dy[1] = -w * w * (y[0] - t.sin()) - 2.0 * 0.2 * w * y[1];
        }
    }

    fn adaptive(rtol: f64, implicit: bool) -> Method {
        let settings = Adaptive {
            rtol,
            atol: rtol,
            initial_step_s: 1e-4,
            min_step_s: 1e-12,
            max_step_s: 1.0,
        };
        if implicit {
            Method::RosenbrockW(settings)
        } else {
            Method::DormandPrince(settings)
        }
    }

    /// Accepted steps and the final state of the spring over 10 s.
    fn spring(m: Method, omega: f64) -> (usize, [f64; 2]) {
        let mut sys = StiffSpring { omega };
        let mut s = Solver::new(m, 2);
        let (mut t, mut y, mut f) = (0.0, [0.0, 0.0], [0.0; 2]);
        sys.rhs(t, &y, &mut f);
        let (mut y1, mut f1) = ([0.0; 2], [0.0; 2]);
        while t < 10.0 {
            t += s.step(&mut sys, t, &y, &f, 10.0, &mut y1, &mut f1).unwrap();
            y = y1;
            f = f1;
        }
        (s.stats.accepted, y)
    }

    #[test]
    fn stiff_modes_do_not_set_the_rosenbrock_step() {
        let (explicit_1e3, _) = spring(adaptive(1e-6, false), 1e3);
        let (implicit_1e3, y_1e3) = spring(adaptive(1e-6, true), 1e3);
        let (implicit_1e4, y_1e4) = spring(adaptive(1e-6, true), 1e4);
        // Dormand-Prince is held to h ω < ~3.3: 10 s at ω = 1000 takes > 3000 steps
        assert!(explicit_1e3 > 3000, "{explicit_1e3}");
        // the L-stable method follows the slow solution at whatever stiffness
        assert!(
            implicit_1e3 < explicit_1e3 / 3,
            "{implicit_1e3} vs {explicit_1e3}"
        );
        assert!(
            (implicit_1e4 as f64) < 1.5 * implicit_1e3 as f64,
            "{implicit_1e4} vs {implicit_1e3}"
        );
        // and that solution is right: x = sin t - (2ζ/ω) cos t + O(1/ω²)
        for (y, w) in [(y_1e3, 1e3), (y_1e4, 1e4)] {
            let x = 10f64.sin() - 0.4 / w * 10f64.cos();
            assert!((y[0] - x).abs() < 2e-6, "x {} vs {x} at ω {w}", y[0]);
        }
    }

    /// The state of `sys` at `t_end`, from `y0` at t = 0, stepped by `s`.
    fn integrate<S: OdeSystem>(sys: &mut S, s: &mut Solver, y0: [f64; 2], t_end: f64) -> [f64; 2] {
        let (mut t, mut y, mut f) = (0.0, y0, [0.0; 2]);
        sys.rhs(t, &y, &mut f);
        let (mut y1, mut f1) = ([0.0; 2], [0.0; 2]);
        while t < t_end - 1e-12 {
            t += s.step(sys, t, &y, &f, t_end, &mut y1, &mut f1).unwrap();
            y = y1;
            f = f1;
        }
        y
    }

    /// `y' = A y`, a decaying rotation: the exact solution is known.
    struct Spiral;
    impl OdeSystem for Spiral {
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = -0.1 * y[0] + y[1];
            dy[1] = -y[0] - 0.1 * y[1];
        }
    }

    /// Error at t = 2 of fixed steps of `h` (tolerances too loose to reject any).
    fn spiral_error(h: f64) -> f64 {
        let m = Method::RosenbrockW(Adaptive {
            rtol: 1.0,
            atol: 1.0,
            initial_step_s: h,
            min_step_s: 1e-12,
            max_step_s: h,
        });
        let mut s = Solver::new(m, 2);
        let y = integrate(&mut Spiral, &mut s, [1.0, 0.0], 2.0);
        assert_eq!(s.stats.rejected, 0);
        let e = (-0.2f64).exp();
        (y[0] - e * 2f64.cos())
            .abs()
            .max((y[1] + e * 2f64.sin()).abs())
    }

    #[test]
    fn ros34pw2_is_third_order() {
        let (e1, e2) = (spiral_error(0.1), spiral_error(0.05));
        // global error O(h^3): halving h divides it by ~8
        let ratio = e1 / e2;
        assert!(ratio > 6.5 && ratio < 9.5, "ratio {ratio} ({e1:e}, {e2:e})");
        assert!(e2 < 1e-5, "{e2:e}");
    }

    /// A swinging pendulum, `θ'' = -sin θ`: its Jacobian changes along the solution.
    struct Pendulum;
    impl OdeSystem for Pendulum {
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[1];
            dy[1] = -y[0].sin();
        }
    }

    /// The pendulum at t = 4 from θ = 1 rad at rest, steps of `h` under `m`.
    fn pendulum(m: Method) -> ([f64; 2], super::super::SolverStats) {
        let mut s = Solver::new(m, 2);
        let y = integrate(&mut Pendulum, &mut s, [1.0, 0.0], 4.0);
        (y, s.stats)
    }

    #[test]
    fn third_order_holds_with_a_jacobian_kept_over_many_steps() {
        // the Jacobian is refreshed every 20 accepted steps only: a Rosenbrock method that
        // needed the exact one would fall to first or second order here
        let (exact, _) = pendulum(Method::DormandPrince(Adaptive {
            rtol: 1e-13,
            atol: 1e-13,
            initial_step_s: 1e-3,
            min_step_s: 1e-12,
            max_step_s: 0.01,
        }));
        let error = |h: f64| {
            let (y, stats) = pendulum(Method::RosenbrockW(Adaptive {
                rtol: 1.0,
                atol: 1.0,
                initial_step_s: h,
                min_step_s: 1e-12,
                max_step_s: h,
            }));
            // one Jacobian per 20 accepted steps (none rejected at this loose tolerance)
            assert_eq!(stats.rejected, 0);
            assert_eq!(stats.jacobians, stats.accepted.div_ceil(20), "{stats:?}");
            (y[0] - exact[0]).abs().max((y[1] - exact[1]).abs())
        };
        let (e1, e2) = (error(0.01), error(0.005));
        let ratio = e1 / e2;
        assert!(ratio > 6.5 && ratio < 9.5, "ratio {ratio} ({e1:e}, {e2:e})");
    }

    /// `y' = sqrt(1 - y)`: finite at `y = 1`, not a hair above it.
    struct Edge;
    impl OdeSystem for Edge {
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = (1.0 - y[0]).sqrt();
        }
    }

    #[test]
    fn a_jacobian_that_is_not_finite_fails_the_step_at_once() {
        let mut s = Solver::new(adaptive(1e-6, true), 1);
        let (y, f0) = ([1.0], [0.0]);
        let (mut y1, mut f1) = ([0.0], [0.0]);
        let got = s.step(&mut Edge, 0.0, &y, &f0, 1.0, &mut y1, &mut f1);
        assert_eq!(got, Err(super::super::StepFailure::NonFinite { t_s: 0.0 }));
        // no smaller step was tried, and the state names the component
        assert_eq!(s.stats.rejected, 0);
        assert!(y1[0].is_nan());
    }
}
