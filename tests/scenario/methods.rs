//! The two adaptive methods against each other on the tutorial scenario
//! (`scenarios/single-chute-descent.yaml`): ROS34PW2 (Rosenbrock-W, third order, L-stable) at
//! the shipped tolerance against Dormand-Prince 5(4) at 100 x tighter, as shipped and with the
//! riser 10 x and 100 x stiffer (where the explicit method's step is held to the line mode).
//! Two methods of different order and stability sharing no stage agree only if both solve the
//! same equations: loads within 0.02 % (issue 16 asks 0.5 % of the shipped method), the
//! closest approach within 0.01 m, touchdown within 0.01 m. Measured when written: 6e-5,
//! 0.003 m and 0.2 mm at worst (the 100 x stiffer riser's opening load, the shipped one's
//! clearance and the 100 x stiffer one's touchdown).

use super::repo;
use canopy_sim::line::TensionLaw;
use canopy_sim::{Adaptive, Method, RunOutput, Scenario, Simulation};

fn tutorial(stiffer: f64, method: impl Fn(Adaptive) -> Method, tighten: f64) -> RunOutput {
    let mut sc: Scenario =
        canopy_config::load_scenario(&repo("scenarios/single-chute-descent.yaml"))
            .unwrap()
            .scenario;
    for l in &mut sc.lines {
        let TensionLaw::Linear {
            stiffness_n_per_m,
            damping_n_s_per_m,
        } = &mut l.law
        else {
            panic!("the tutorial's riser is linear");
        };
        *stiffness_n_per_m *= stiffer;
        *damping_n_s_per_m *= stiffer;
    }
    let Method::DormandPrince(shipped) = sc.method else {
        panic!("the tutorial ships Dormand-Prince");
    };
    sc.method = method(Adaptive {
        rtol: shipped.rtol / tighten,
        atol: shipped.atol / tighten,
        ..shipped
    });
    Simulation::new(sc).unwrap().run().unwrap()
}

#[test]
fn rosenbrock_w_agrees_with_tight_dormand_prince_on_the_tutorial_at_any_riser_stiffness() {
    for stiffer in [1.0, 10.0, 100.0] {
        let reference = tutorial(stiffer, Method::DormandPrince, 100.0);
        let out = tutorial(stiffer, Method::RosenbrockW, 1.0);
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert_eq!(out.lines.len(), reference.lines.len());
        assert!(!out.lines.is_empty());
        for (l, r) in out.lines.iter().zip(&reference.lines) {
            for (what, a, b) in [
                ("snatch", l.snatch_peak_n, r.snatch_peak_n),
                ("opening", l.opening_peak_n, r.opening_peak_n),
                ("peak", l.peak_n, r.peak_n),
            ] {
                assert!(
                    rel(a, b) < 2e-4,
                    "riser x{stiffer}: {} {what} {a} N vs {b} N",
                    l.line
                );
            }
        }
        assert_eq!(out.clearances.len(), reference.clearances.len());
        assert!(!out.clearances.is_empty());
        for (c, r) in out.clearances.iter().zip(&reference.clearances) {
            assert!(
                (c.min_clearance_m - r.min_clearance_m).abs() < 0.01,
                "riser x{stiffer}: {}-{} clearance {} m vs {} m",
                c.a,
                c.b,
                c.min_clearance_m,
                r.min_clearance_m
            );
        }
        assert_eq!(out.touchdowns.len(), reference.touchdowns.len());
        assert!(!out.touchdowns.is_empty());
        for (t, r) in out.touchdowns.iter().zip(&reference.touchdowns) {
            let miss = (t.downrange_m - r.downrange_m).hypot(t.crossrange_m - r.crossrange_m);
            assert!(
                miss < 0.01,
                "riser x{stiffer}: {} lands {miss} m off",
                t.body
            );
        }
    }
}
