//! `canopy sim` and `canopy validate`: one scenario, deterministic.

use crate::failure::{ExitStatus, Failure, default_unreadable, input, output};
use crate::outputs::{replace_dir, temp_sibling, write_outputs};
use crate::DEFAULT_SCENARIO;
use canopy_sim::Simulation;
use std::path::Path;
use std::time::Instant;

/// `canopy sim`.
pub fn run_sim(path: Option<&Path>, out: &Path, history_rate: f64, quiet: bool) -> Result<(), Failure> {
    if !(history_rate >= 0.0 && history_rate.is_finite()) {
        return Err(input(anyhow::anyhow!(
            "--history-rate must be >= 0, got {history_rate}"
        )));
    }
    let loaded = match path {
        Some(p) => canopy_config::load_scenario(p).map_err(input)?,
        None => canopy_config::load_scenario(Path::new(DEFAULT_SCENARIO)).map_err(|e| {
            if e.line == 0 {
                default_unreadable(
                    "scenario",
                    DEFAULT_SCENARIO,
                    "name one: canopy sim SCENARIO",
                    e,
                )
            } else {
                input(e)
            }
        })?,
    };
    let start = Instant::now();
    let mut sim = Simulation::new(loaded.scenario.clone()).map_err(input)?;
    if history_rate > 0.0 {
        sim.record_history(history_rate);
    }
    let result = sim.run();
    let wall_s = start.elapsed().as_secs_f64();
    let run = result.map_err(|e| Failure {
        code: ExitStatus::SimulationFailed,
        error: anyhow::anyhow!("simulation failed: {e}"),
    })?;
    let tmp = temp_sibling(out);
    write_outputs(&tmp, &loaded, &run, wall_s, &[]).map_err(output)?;
    replace_dir(&tmp, out).map_err(output)?;
    if !quiet {
        say_block!(crate::summary::human(&loaded.scenario, &run, wall_s));
        say!("wrote {}", out.display());
    }
    Ok(())
}

/// `canopy validate`.
pub fn validate(path: &Path) -> Result<(), Failure> {
    let loaded = canopy_config::load_scenario(path).map_err(input)?;
    let s = &loaded.scenario;
    let n = |k: usize, one: &str, many: &str| {
        if k == 1 {
            format!("1 {one}")
        } else {
            format!("{k} {many}")
        }
    };
    say!(
        "{}: ok ({}, {}, {}, {}, {})",
        path.display(),
        n(s.parts.len(), "part", "parts"),
        n(s.bodies.len(), "body", "bodies"),
        n(s.lines.len(), "line", "lines"),
        n(s.nodes.len(), "node", "nodes"),
        n(s.events.len(), "event", "events")
    );
    // the composite a flight project compares with its mass-properties data sheet
    for (i, b) in s.bodies.iter().enumerate() {
        if b.initial.is_none() {
            continue;
        }
        let (m, cg, inertia) = canopy_sim::initial_mass_properties(s, canopy_sim::BodyId(i));
        let off = [inertia[(0, 1)], inertia[(0, 2)], inertia[(1, 2)]];
        say!(
            "  {} at the start: {:.1} kg, cg [{:.3}, {:.3}, {:.3}] m, inertia (xx, yy, zz) [{:.0}, {:.0}, {:.0}] kg m^2, (xy, xz, yz) [{:.0}, {:.0}, {:.0}]",
            b.name, m, cg.x, cg.y, cg.z,
            inertia[(0, 0)], inertia[(1, 1)], inertia[(2, 2)], off[0], off[1], off[2]
        );
    }
    Ok(())
}
