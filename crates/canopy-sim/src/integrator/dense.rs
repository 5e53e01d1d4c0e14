//! Continuous extension of an accepted step: the solution at any time inside it, for event
//! location, observers and the time history, without re-stepping.
//!
//! Dormand-Prince 5(4): the fourth-order dense output of Shampine (Math. Comp. 46, 1986), as in
//! Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.6 (their DOPRI5's `CONTD5`). With
//! `θ = (t - t0)/h`, `Δ = y1 - y0`:
//! `y(θ) = y0 + θ (Δ + (1-θ) (h f0 - Δ + θ (Δ - h f1 - (h f0 - Δ) + (1-θ) h Σ d_i k_i)))`.
//! RK4 and Rosenbrock-W: the same form without the last term, which is the cubic Hermite
//! interpolant through `y0, f0, y1, f1`.

const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The interpolant of one step over `[t0, t0 + h]`.
#[derive(Clone, Debug)]
pub struct DenseStep {
    t0: f64,
    h: f64,
    /// `y0`, `Δ`, `h f0 - Δ`, `Δ - h f1 - (h f0 - Δ)`, `h Σ d_i k_i`.
    coefficients: [Vec<f64>; 5],
}

impl DenseStep {
    /// Storage for `n` components, covering no time yet.
    pub fn new(n: usize) -> Self {
        DenseStep {
            t0: f64::NAN,
            h: 0.0,
            coefficients: std::array::from_fn(|_| vec![0.0; n]),
        }
    }

    /// Start of the step, s.
    pub fn start_s(&self) -> f64 {
        self.t0
    }

    /// End of the step, s.
    pub fn end_s(&self) -> f64 {
        self.t0 + self.h
    }

    /// Fills the cubic Hermite part from the step's ends, over the index runs `runs`
    /// (`(start, end)`, end exclusive); every other component has no derivative and is held
    /// at `y0`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn set_hermite(
        &mut self,
        t0: f64,
        h: f64,
        y0: &[f64],
        f0: &[f64],
        y1: &[f64],
        f1: &[f64],
        runs: &[(usize, usize)],
    ) {
        self.t0 = t0;
        self.h = h;
        let [c0, c1, c2, c3, c4] = &mut self.coefficients;
        c0.copy_from_slice(y0);
        for c in [&mut *c1, &mut *c2, &mut *c3, &mut *c4] {
            c.fill(0.0);
        }
        for &(a, b) in runs {
            for i in a..b {
                let delta = y1[i] - y0[i];
                let slope0 = h * f0[i] - delta;
                c1[i] = delta;
                c2[i] = slope0;
                c3[i] = delta - h * f1[i] - slope0;
            }
        }
    }

    /// The cubic Hermite interpolant (used for fixed-step RK4), over every component.
    pub fn hermite(&mut self, t0: f64, h: f64, y0: &[f64], f0: &[f64], y1: &[f64], f1: &[f64]) {
        self.set_hermite(t0, h, y0, f0, y1, f1, &[(0, y0.len())]);
    }

    /// Shampine's interpolant of a Dormand-Prince step from its stages `k2..k7` (`k7` is
    /// `f(t0 + h, y1)`), over the index runs the step advanced (`runs`; the other components
    /// are held at `y0`).
    #[allow(clippy::too_many_arguments)]
    pub fn dormand_prince(
        &mut self,
        t0: f64,
        h: f64,
        y0: &[f64],
        f0: &[f64],
        y1: &[f64],
        stages: [&[f64]; 6],
        runs: &[(usize, usize)],
    ) {
        let [_k2, k3, k4, k5, k6, k7] = stages;
        self.set_hermite(t0, h, y0, f0, y1, k7, runs);
        let c4 = &mut self.coefficients[4];
        for &(a, b) in runs {
            for i in a..b {
                c4[i] = h
                    * (D1 * f0[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            }
        }
    }

    /// Normalised time of `t` in the step.
    fn theta(&self, t: f64) -> f64 {
        if self.h == 0.0 {
            1.0
        } else {
            (t - self.t0) / self.h
        }
    }

    /// Component `i` at time `t`.
    pub fn component(&self, i: usize, t: f64) -> f64 {
        let th = self.theta(t);
        let th1 = 1.0 - th;
        let [c0, c1, c2, c3, c4] = &self.coefficients;
        c0[i] + th * (c1[i] + th1 * (c2[i] + th * (c3[i] + th1 * c4[i])))
    }

    /// The whole state at time `t`.
    pub fn state(&self, t: f64, out: &mut [f64]) {
        for (i, v) in out.iter_mut().enumerate() {
            *v = self.component(i, t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Adaptive, Method, OdeSystem, Solver};

    /// `y' = A y` with a rotation and a decay: exact solution known.
    struct Spiral;
    impl OdeSystem for Spiral {
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = -0.1 * y[0] + y[1];
            dy[1] = -y[0] - 0.1 * y[1];
        }
    }

    fn exact(t: f64) -> [f64; 2] {
        let e = (-0.1 * t).exp();
        [e * t.cos(), -e * t.sin()]
    }

    /// Largest interpolation error over one step of `h` from the exact state at 0.5.
    fn worst_error(method: Method, h: f64) -> (f64, f64) {
        let mut solver = Solver::new(method, 2);
        let t0 = 0.5;
        let y0 = exact(t0);
        let mut f0 = [0.0; 2];
        Spiral.rhs(t0, &y0, &mut f0);
        let (mut y1, mut f1) = ([0.0; 2], [0.0; 2]);
        let taken = solver
            .step(&mut Spiral, t0, &y0, &f0, t0 + h, &mut y1, &mut f1)
            .unwrap();
        assert_eq!(taken, h);
        let dense = solver.dense();
        let mut worst: f64 = 0.0;
        let mut y = [0.0; 2];
        for j in 0..=20 {
            let t = t0 + h * j as f64 / 20.0;
            dense.state(t, &mut y);
            let e = exact(t);
            worst = worst.max((y[0] - e[0]).abs().max((y[1] - e[1]).abs()));
        }
        dense.state(t0 + h, &mut y);
        // the end of the interpolant is the step's own end, bit for bit
        assert_eq!(y, y1);
        dense.state(t0, &mut y);
        assert_eq!(y, y0);
        (worst, (y1[0] - exact(t0 + h)[0]).abs())
    }

    #[test]
    fn dormand_prince_dense_output_is_fourth_order() {
        let fixed = |h| {
            Method::DormandPrince(Adaptive {
                rtol: 1.0,
                atol: 1.0,
                initial_step_s: h,
                min_step_s: 1e-12,
                max_step_s: h,
            })
        };
        let (e1, _) = worst_error(fixed(0.25), 0.25);
        let (e2, _) = worst_error(fixed(0.125), 0.125);
        // local error of a 4th-order interpolant: O(h^5), so halving h divides it by ~32
        let ratio = e1 / e2;
        assert!(
            ratio > 24.0 && ratio < 40.0,
            "error ratio {ratio} ({e1:e}, {e2:e})"
        );
        assert!(e2 < 1e-7, "{e2:e}");
    }

    #[test]
    fn rk4_dense_output_is_the_cubic_hermite_interpolant() {
        let (e1, _) = worst_error(Method::Rk4 { step_s: 0.25 }, 0.25);
        let (e2, _) = worst_error(Method::Rk4 { step_s: 0.125 }, 0.125);
        // cubic Hermite: O(h^4) interpolation error, ratio ~16
        let ratio = e1 / e2;
        assert!(ratio > 12.0 && ratio < 20.0, "error ratio {ratio}");
    }
}
