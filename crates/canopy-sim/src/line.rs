//! Massless tension-only spring-damper lines (risers, bridles, suspension lines).
//!
//! Queen & Raiszadeh (AIAA 2002-4617): tension is a function of strain and strain rate when the
//! attach-point distance exceeds the unstretched length, zero otherwise — a line never pushes.
//! Linear law: `T = max(0, k (d - L0) + c ḋ)` for `d > L0`, else 0. Nonlinear law: `k(ε)` and
//! `c(ε̇)` tabulated against strain `ε = (d - L0)/L0` and strain rate `ε̇ = ḋ / L0`.

use crate::table::Table1;

/// Most lines one node may join (validated), so a node's balance needs no allocation.
pub const MAX_NODE_LINES: usize = 16;

/// What [`TensionLaw::read`] gives, N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// The law's tension, `max(0, k e + c ė)` for `e > 0`, else 0.
    pub tension_n: f64,
    /// `k e + c ė` at any extension.
    pub taut_n: f64,
    /// `k e + c min(ė, 0)`.
    pub pull_n: f64,
}

/// Tension law of a line.
#[derive(Clone, Debug, PartialEq)]
pub enum TensionLaw {
    /// Constant stiffness and damping.
    Linear {
        /// Stiffness, N/m.
        stiffness_n_per_m: f64,
        /// Damping, N s/m.
        damping_n_s_per_m: f64,
    },
    /// Stiffness against strain and damping against strain rate.
    Tabulated {
        /// Stiffness (N/m) against strain (-).
        stiffness_n_per_m: Table1,
        /// Damping (N s/m) against strain rate (1/s).
        damping_n_s_per_m: Table1,
    },
}

impl TensionLaw {
    /// Tension (N) for extension `e_m = d - L0` and extension rate `e_dot_mps`.
    pub fn tension(&self, e_m: f64, e_dot_mps: f64, l0_m: f64) -> f64 {
        if e_m <= 0.0 {
            return 0.0;
        }
        let (k, c) = self.coefficients(e_m, e_dot_mps, l0_m);
        (k * e_m + c * e_dot_mps).max(0.0)
    }

    /// The law's readings at one extension and rate, from one look-up of `k` and `c`: the
    /// clamped tension ([`TensionLaw::tension`]), the unclamped `k e + c ė` a line held taut
    /// between two located crossings follows smoothly across them, and the pull
    /// `k e + c min(ė, 0)`. The pull is positive exactly where the clamped tension is (with
    /// `k > 0` and `c >= 0`: a stretching line pulls once `e > 0`, a shortening one while its
    /// spring outweighs its damper) and continuous across both ways of going slack, so its
    /// zero is the instant to locate.
    pub fn read(&self, e_m: f64, e_dot_mps: f64, l0_m: f64) -> Reading {
        let (k, c) = self.coefficients(e_m, e_dot_mps, l0_m);
        let taut_n = k * e_m + c * e_dot_mps;
        Reading {
            tension_n: if e_m > 0.0 { taut_n.max(0.0) } else { 0.0 },
            taut_n,
            pull_n: k * e_m + c * e_dot_mps.min(0.0),
        }
    }

    /// Stiffness and damping in effect at this extension and rate.
    #[inline]
    pub fn coefficients(&self, e_m: f64, e_dot_mps: f64, l0_m: f64) -> (f64, f64) {
        match self {
            TensionLaw::Linear {
                stiffness_n_per_m,
                damping_n_s_per_m,
            } => (*stiffness_n_per_m, *damping_n_s_per_m),
            TensionLaw::Tabulated {
                stiffness_n_per_m,
                damping_n_s_per_m,
            } => (
                stiffness_n_per_m.eval(e_m / l0_m),
                damping_n_s_per_m.eval(e_dot_mps / l0_m),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn never_pushes() {
        let l = TensionLaw::Linear {
            stiffness_n_per_m: 1000.0,
            damping_n_s_per_m: 100.0,
        };
        assert_eq!(l.tension(-0.1, 5.0, 10.0), 0.0);
        assert_eq!(l.tension(0.01, -5.0, 10.0), 0.0);
        assert_eq!(l.tension(0.1, 0.5, 10.0), 150.0);
    }

    /// The pull is positive exactly where the law pulls, on both laws and on both sides of
    /// each way of going slack, and the reading's tension is the law's.
    #[test]
    fn the_pull_is_positive_exactly_where_the_line_pulls() {
        let linear = TensionLaw::Linear {
            stiffness_n_per_m: 1000.0,
            damping_n_s_per_m: 100.0,
        };
        let tabulated = TensionLaw::Tabulated {
            stiffness_n_per_m: Table1::new(vec![0.0, 0.01, 0.1], vec![200.0, 1000.0, 3000.0])
                .unwrap(),
            damping_n_s_per_m: Table1::new(vec![-1.0, 0.0, 1.0], vec![50.0, 100.0, 150.0]).unwrap(),
        };
        for law in [linear, tabulated] {
            for i in -40..=40 {
                for j in -40..=40 {
                    let (e, rate) = (i as f64 * 2.5e-3, j as f64 * 0.05);
                    let r = law.read(e, rate, 10.0);
                    assert_eq!(r.tension_n, law.tension(e, rate, 10.0), "{e} {rate}");
                    assert_eq!(
                        r.pull_n > 0.0,
                        r.tension_n > 0.0,
                        "{law:?} at {e} m, {rate} m/s"
                    );
                    if e > 0.0 && r.tension_n > 0.0 {
                        assert_eq!(r.taut_n, r.tension_n);
                    }
                }
            }
        }
    }
}
