//! What the vehicle decided on board, run by run: the entry guidance's bank reversals, the
//! separation altitude it chose, and which events a backup trigger fired.

use super::*;
use canopy_summary::columns as col;

/// The onboard-decisions section, or None when the campaign records none of them.
pub(super) fn onboard(t: &Table) -> Option<OnboardReport> {
    let reversals = t.finite("guidance.reversals");
    let mut counts: Vec<ReversalCount> = Vec::new();
    for r in &reversals {
        let k = *r as u32;
        match counts.iter_mut().find(|c| c.reversals == k) {
            Some(c) => c.runs += 1,
            None => counts.push(ReversalCount {
                reversals: k,
                runs: 1,
            }),
        }
    }
    counts.sort_by_key(|c| c.reversals);
    let separation = t.finite("guidance.separation.altitude_agl_m");
    let backups: Vec<BackupReport> = names_between(t, "event.", ".by_backup")
        .into_iter()
        .map(|event| {
            let v = t.finite(&col::event_by_backup(&event));
            BackupReport {
                fired_by_backup: v.iter().filter(|x| **x == 1.0).count(),
                fired: v.len(),
                event,
            }
        })
        .collect();
    if reversals.is_empty() && separation.is_empty() && backups.is_empty() {
        return None;
    }
    Some(OnboardReport {
        reversals: counts,
        mean_reversals: (!reversals.is_empty())
            .then(|| reversals.iter().sum::<f64>() / reversals.len() as f64),
        separation_altitude_m: (!separation.is_empty()).then(|| stats(&separation)),
        backups,
    })
}
