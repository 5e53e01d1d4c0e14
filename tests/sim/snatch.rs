//! Case 3: snatch in vacuum. Two point masses, the canopy leaving the vehicle at the paper's
//! mortar speed of 36.576 m/s; the line goes taut at L0. Reference: the damped oscillator on
//! the reduced mass μ = m1 m2/(m1 + m2) with x(0) = 0, ẋ(0) = v0,
//! x = v0/ωd e^{-ζωn t} sin ωd t, tension T = k x + c ẋ until T falls to zero, after which the
//! bodies coast apart at the rebound speed -ẋ(t_slack). Tolerances: line-stretch time 1e-9 s
//! (the event tolerance), first peak tension 1e-5 relative, rebound speed 1e-6 relative.

use super::common::*;
use canopy_sim::line::TensionLaw;
use canopy_sim::*;

const M1: f64 = 2000.0;
const M2: f64 = 50.0;
const K: f64 = 60000.0; // N/m, the paper's riser stiffness
const C: f64 = 600.0; // N s/m, the paper's riser damping
const V0: f64 = 36.576;
const L0: f64 = 20.0;
const D0: f64 = 1.0;

struct Oscillator {
    wn: f64,
    zeta: f64,
    wd: f64,
}

impl Oscillator {
    fn new() -> Self {
        let mu = M1 * M2 / (M1 + M2);
        let wn = (K / mu).sqrt();
        let zeta = C / (2.0 * (K * mu).sqrt());
        Oscillator {
            wn,
            zeta,
            wd: wn * (1.0 - zeta * zeta).sqrt(),
        }
    }
    fn x(&self, t: f64) -> f64 {
        V0 / self.wd * (-self.zeta * self.wn * t).exp() * (self.wd * t).sin()
    }
    fn xdot(&self, t: f64) -> f64 {
        let s = self.zeta * self.wn;
        V0 * (-s * t).exp() * ((self.wd * t).cos() - s / self.wd * (self.wd * t).sin())
    }
    fn tension(&self, t: f64) -> f64 {
        K * self.x(t) + C * self.xdot(t)
    }
}

/// Root of `f` in [a, b] by bisection (f(a) and f(b) of opposite sign).
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// The two masses and their line, the canopy 1 m from the vehicle and leaving at `V0`.
fn two_masses_on_a_riser() -> (Scenario, LineId) {
    let mut sc = flat_vacuum(0.0);
    let pv = sc.add_part(part("vehicle", M1, Vec3::zeros(), [1.0, 1.0, 1.0]));
    let pc = sc.add_part(part("canopy", M2, Vec3::zeros(), [1.0, 1.0, 1.0]));
    sc.add_body(body(
        "vehicle",
        vec![pv],
        Dof::Three,
        Some(state([0.0; 3], [0.0; 3], [0.0; 3])),
    ));
    sc.add_body(body(
        "canopy",
        vec![pc],
        Dof::Three,
        Some(state([D0, 0.0, 0.0], [V0, 0.0, 0.0], [0.0; 3])),
    ));
    let line = sc.add_line(LineSpec {
        name: "riser".into(),
        a: Endpoint::Part {
            part: pv,
            point_m: Vec3::zeros(),
        },
        b: Endpoint::Part {
            part: pc,
            point_m: Vec3::zeros(),
        },
        unstretched_length_m: L0,
        law: TensionLaw::Linear {
            stiffness_n_per_m: K,
            damping_n_s_per_m: C,
        },
        connected: true,
    });
    (sc, line)
}

#[test]
fn snatch_peak_and_rebound_match_the_damped_oscillator() {
    let osc = Oscillator::new();
    let (mut sc, line) = two_masses_on_a_riser();
    let stretch = sc.add_event(EventSpec {
        name: "line_stretch".into(),
        trigger: Trigger {
            quantity: Quantity::LineExtension(line),
            direction: Direction::Rising,
            threshold: 0.0,
        },
        backup: None,
        armed_by: None,
        actions: vec![],
    });
    sc.add_event(EventSpec {
        name: "back_inside_l0".into(),
        trigger: Trigger {
            quantity: Quantity::LineExtension(line),
            direction: Direction::Falling,
            threshold: 0.0,
        },
        backup: None,
        armed_by: Some(stretch),
        actions: vec![Action::EndRun],
    });
    sc.method = dopri(1e-11, 1e-9, 2e-3);
    let mut sim = Simulation::new(sc).unwrap();
    run_until(&mut sim, f64::INFINITY);
    let rel_v = sim.body_state(BodyId(1)).1.x - sim.body_state(BodyId(0)).1.x;
    let out = sim.finish();

    let t_ls_exact = (L0 - D0) / V0;
    let t_ls = out.events[0].time_s;
    assert_eq!(out.events[0].name, "line_stretch");
    assert!(
        (t_ls - t_ls_exact).abs() < 1e-9,
        "line stretch at {t_ls}, exact {t_ls_exact}"
    );

    // analytic peak: dT/dt = 0 between 0 and a quarter period
    let dtdt = |t: f64| (osc.tension(t + 1e-7) - osc.tension(t - 1e-7)) / 2e-7;
    let t_pk = bisect(dtdt, 1e-6, 0.5 * std::f64::consts::PI / osc.wd);
    let peak = osc.tension(t_pk);
    let got = out.lines[0].peak_n;
    assert!(rel(got, peak) < 1e-5, "peak {got} N vs analytic {peak} N");
    assert!((out.lines[0].peak_time_s - (t_ls_exact + t_pk)).abs() < 1e-4);

    // slack where T returns to zero, then the bodies coast
    let t_slack = bisect(|t| osc.tension(t), t_pk, std::f64::consts::PI / osc.wd);
    let rebound = -osc.xdot(t_slack);
    assert!(
        rel(-rel_v, rebound) < 1e-6,
        "rebound {} m/s vs analytic {rebound} m/s",
        -rel_v
    );
}

/// The instants the riser goes taut and slack are located as step boundaries at the tutorial's
/// ordinary tolerances (rtol 1e-7, atol 1e-6): taut within the event tolerance (1e-9 s) of
/// the exact instant (free flight before it), slack within 1e-7 s (the zero of the step's
/// interpolant, itself accurate to the tolerance: 4.5e-8 s off here). No step straddles the
/// kink of the tension-only law: no more than 2 rejected steps in the whole run, and the
/// rebound speed within 1e-5 relative (5.6e-6 here: the global error of the half period at
/// these tolerances).
#[test]
fn the_riser_going_taut_and_slack_are_located_at_ordinary_tolerances() {
    let osc = Oscillator::new();
    let (mut sc, line) = two_masses_on_a_riser();
    sc.method = dopri(1e-7, 1e-6, 0.5);
    let t_ls = (L0 - D0) / V0;
    let dtdt = |t: f64| (osc.tension(t + 1e-7) - osc.tension(t - 1e-7)) / 2e-7;
    let t_pk = bisect(dtdt, 1e-6, 0.5 * std::f64::consts::PI / osc.wd);
    let t_slack = t_ls + bisect(|t| osc.tension(t), t_pk, std::f64::consts::PI / osc.wd);
    let mut sim = Simulation::new(sc).unwrap();
    let mut points = vec![sim.time_s()];
    while sim.time_s() < t_slack + 1.0 {
        sim.advance().expect("run failed");
        points.push(sim.time_s());
        assert!(sim.line_tension(line) >= 0.0, "a line never pushes");
    }
    let nearest = |t: f64| {
        points
            .iter()
            .map(|p| (p - t).abs())
            .fold(f64::INFINITY, f64::min)
    };
    assert!(nearest(t_ls) < 1e-9, "taut {} s off", nearest(t_ls));
    assert!(nearest(t_slack) < 1e-7, "slack {} s off", nearest(t_slack));
    let rel_v = sim.body_state(BodyId(1)).1.x - sim.body_state(BodyId(0)).1.x;
    let rebound = -osc.xdot(t_slack - t_ls);
    assert!(
        rel(-rel_v, rebound) < 1e-5,
        "rebound {} m/s vs analytic {rebound} m/s",
        -rel_v
    );
    let rejected = sim.solver_stats().rejected;
    assert!(rejected <= 2, "{rejected} rejected steps");
}

/// The diagnostic Jacobian (`Simulation::flying_jacobian`, which the `stiff_modes` example
/// reads) of the two masses on a taut riser: its fastest eigenvalues are the damped
/// oscillator's, `-ζ ωn ± i ωd`, within 1e-6 relative (central differences; the riser's
/// lateral stiffness T/d is three orders of magnitude below k, so its modes are far slower).
#[test]
fn the_jacobian_of_a_taut_riser_has_the_oscillator_s_eigenvalues() {
    let osc = Oscillator::new();
    // the run 0.02 s after line stretch, taut
    let taut = || {
        let (mut sc, line) = two_masses_on_a_riser();
        sc.method = dopri(1e-9, 1e-9, 0.01);
        let mut sim = Simulation::new(sc).unwrap();
        while sim.time_s() < (L0 - D0) / V0 + 0.02 {
            sim.advance().expect("run failed");
        }
        (sim, line)
    };
    let (mut sim, line) = taut();
    assert!(sim.line_tension(line) > 0.0, "the riser is taut");
    let (components, jacobian) = sim.flying_jacobian();
    let n = components.len();
    assert_eq!(n, 26, "two bodies of 13 components");
    assert_eq!(
        components[13],
        (BodyId(1), 0),
        "the canopy's position first"
    );
    let m = nalgebra::DMatrix::from_row_slice(n, n, &jacobian);
    let fastest = m
        .complex_eigenvalues()
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap();
    let expected = nalgebra::Complex::new(-osc.zeta * osc.wn, osc.wd);
    assert!(
        (fastest.re - expected.re).abs() < 1e-6 * expected.norm()
            && (fastest.im.abs() - expected.im).abs() < 1e-6 * expected.norm(),
        "fastest eigenvalue {fastest}, the oscillator's {expected}"
    );
    // the diagnosis leaves the run as it was: it goes on exactly as an undiagnosed one
    let (mut twin, _) = taut();
    assert_eq!(sim.time_s(), twin.time_s());
    for _ in 0..50 {
        sim.advance().expect("run failed");
        twin.advance().expect("run failed");
    }
    assert_eq!(sim.time_s(), twin.time_s());
    assert_eq!(sim.body_state(BodyId(1)), twin.body_state(BodyId(1)));
    assert_eq!(sim.line_tension(line), twin.line_tension(line));
}
