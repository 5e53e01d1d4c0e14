//! Observers: peak line loads (overall, snatch, opening), deploy conditions (recorded by `actions` at the detach) and the summary they make at the end (recontact is `recontact`).
//!
//! Line loads are located in continuous time: the tension is sampled at every accepted point,
//! and around each sampled local maximum the true maximum is found on the steps' continuous
//! extension (golden-section search over the two steps around it), so a peak does not depend
//! on where the steps happened to end.
//!
//! Snatch and opening (after line stretch of the observed chute, `start_inflation`):
//! - the snatch peak is the largest tension inside the snatch window while the snatch is open;
//!   the snatch closes at the first of: the tension falling below half of its snatch peak, a
//!   local minimum at least 10 % below it (the trough before the canopy's drag builds), or the
//!   window's end;
//! - the opening peak is the largest local maximum after the snatch closed, and is NaN ("none")
//!   if there is none (a snatch in vacuum decays without another maximum).

use super::Simulation;
use super::dynamics::evaluate;
use crate::integrator::DenseStep;
use crate::output::{EndReason, LineLoads, RunOutput};

/// Running maximum of the samples offered, and when it occurred. A minimum is tracked as the
/// maximum of the negated quantity; refinement between samples is [`SeriesTracker`]'s job.
#[derive(Clone, Debug)]
pub(crate) struct RunningMax {
    pub best: f64,
    pub time: f64,
}

impl RunningMax {
    pub fn new() -> Self {
        RunningMax {
            best: f64::NEG_INFINITY,
            time: f64::NAN,
        }
    }

    pub fn offer(&mut self, t: f64, v: f64) {
        if v > self.best {
            self.best = v;
            self.time = t;
        }
    }

    /// The maximum and its time, or `(NaN, NaN)` if nothing finite was offered.
    fn or_none(&self) -> (f64, f64) {
        if self.best.is_finite() {
            (self.best, self.time)
        } else {
            (f64::NAN, f64::NAN)
        }
    }

    /// The maximum and its time, or `(0, NaN)` if nothing finite was offered.
    fn or_zero(&self) -> (f64, f64) {
        if self.best.is_finite() {
            (self.best, self.time)
        } else {
            (0.0, f64::NAN)
        }
    }
}

/// The last three samples of a series, to refine local maxima.
#[derive(Clone, Debug)]
pub(crate) struct SeriesTracker {
    last: Vec<(f64, f64)>,
}

impl SeriesTracker {
    pub fn new() -> Self {
        SeriesTracker {
            last: Vec::with_capacity(3),
        }
    }

    fn is_empty(&self) -> bool {
        self.last.is_empty()
    }

    /// Adds a sample; a sample at a time already seen (after an event action) replaces it.
    pub fn push(&mut self, t: f64, v: f64) {
        if let Some(&(tl, _)) = self.last.last()
            && t <= tl
        {
            self.last.pop();
        }
        self.last.push((t, v));
        if self.last.len() > 3 {
            self.last.remove(0);
        }
    }

    /// The last three samples, oldest first.
    fn last_three(&self) -> Option<[(f64, f64); 3]> {
        (self.last.len() == 3).then(|| [self.last[0], self.last[1], self.last[2]])
    }
}

/// Peak tensions of one line.
#[derive(Clone, Debug)]
pub(crate) struct LineObserverState {
    overall: RunningMax,
    snatch: RunningMax,
    opening: RunningMax,
    /// When the snatch closed, s (see module docs).
    snatch_closed_at: Option<f64>,
    series: SeriesTracker,
    /// Centre time of the last window searched, so a repeated sample does not search it again.
    last_searched: f64,
}

impl LineObserverState {
    pub fn new() -> Self {
        LineObserverState {
            overall: RunningMax::new(),
            snatch: RunningMax::new(),
            opening: RunningMax::new(),
            snatch_closed_at: None,
            series: SeriesTracker::new(),
            last_searched: f64::NAN,
        }
    }

    /// Whether a local maximum near `t` that may reach `bound` could raise a reported peak;
    /// one that cannot is not worth locating (the steady descent's small wiggles).
    fn could_raise(&self, t: f64, bound: f64, stretch: Option<(f64, f64)>) -> bool {
        if bound > self.overall.best {
            return true;
        }
        match (stretch, self.snatch_closed_at) {
            (Some(_), Some(closed)) if t > closed => bound > self.opening.best,
            (Some((t_ls, window_s)), None) => {
                t >= t_ls && t <= t_ls + window_s && bound > self.snatch.best
            }
            _ => false,
        }
    }

    /// Offers a local maximum (located or sampled) to the snatch or opening peak.
    fn offer_local_max(&mut self, t: f64, v: f64, stretch: Option<(f64, f64)>) {
        self.overall.offer(t, v);
        let Some((t_ls, window_s)) = stretch else {
            return;
        };
        match self.snatch_closed_at {
            Some(closed) if t > closed => self.opening.offer(t, v),
            None if t >= t_ls && t <= t_ls + window_s => self.snatch.offer(t, v),
            _ => {}
        }
    }

    /// Offers a sample: to the overall and snatch peaks, and to the snatch's closing rule.
    fn offer_sample(&mut self, t: f64, v: f64, stretch: Option<(f64, f64)>) {
        self.overall.offer(t, v);
        let Some((t_ls, window_s)) = stretch else {
            return;
        };
        if self.snatch_closed_at.is_some() || t < t_ls {
            return;
        }
        if t > t_ls + window_s || (self.snatch.best > 1.0 && v < 0.5 * self.snatch.best) {
            self.snatch_closed_at = Some(t);
        } else {
            self.snatch.offer(t, v);
        }
    }

    /// Closes the snatch at a sampled local minimum well below its peak (the trough).
    fn offer_local_min(&mut self, t: f64, v: f64, stretch: Option<(f64, f64)>) {
        if stretch.is_some_and(|(t_ls, _)| t > t_ls)
            && self.snatch_closed_at.is_none()
            && self.snatch.best > 1.0
            && v < 0.9 * self.snatch.best
        {
            self.snatch_closed_at = Some(t);
        }
    }
}

/// Maximum of `f` over `[a, c]` given an interior `b` with `f(b) >= f(a), f(c)`, by golden-
/// section search to a bracket of `1e-6 (c - a)` (or 60 iterations); returns the best point
/// seen.
fn golden_max(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, fb: f64, c: f64) -> (f64, f64) {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let (mut lo, mut hi) = (a, c);
    let mut best = (b, fb);
    let tol = 1e-6 * (c - a);
    // start from the golden points of the whole bracket; keep the sampled middle as a floor
    let mut x1 = hi - INV_PHI * (hi - lo);
    let mut x2 = lo + INV_PHI * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    // at most 60 iterations (0.618^60 ~ 3e-13): a bracket below the resolution of t never shrinks
    for _ in 0..60 {
        if hi - lo <= tol {
            break;
        }
        if f1 >= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - INV_PHI * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + INV_PHI * (hi - lo);
            f2 = f(x2);
        }
    }
    for (x, v) in [(x1, f1), (x2, f2)] {
        if v > best.1 {
            best = (x, v);
        }
    }
    best
}

impl Simulation {
    /// Tension of line `line` at time `t` inside the last two steps, from their continuous
    /// extensions (evaluated with the current discrete state).
    fn tension_between_samples(
        &mut self,
        line: usize,
        t: f64,
        y: &mut [f64],
        dy: &mut [f64],
    ) -> f64 {
        let dense: &DenseStep = if t < self.previous_dense.end_s() {
            &self.previous_dense
        } else {
            self.solver.dense()
        };
        dense.state(t, y);
        evaluate(
            &self.scenario,
            &self.discrete,
            t,
            y,
            dy,
            &mut self.side_eval,
        );
        self.solver.stats.rhs_evals += 1;
        self.side_eval.lines[line].tension_n
    }

    /// Updates observers from the evaluation at the current point.
    pub(super) fn observe(&mut self) {
        let t = self.t;
        let mut line_observers = std::mem::take(&mut self.line_observers);
        let mut y = std::mem::take(&mut self.y_trial);
        let mut dy = std::mem::take(&mut self.f_trial);
        for (li, o) in line_observers.iter_mut().enumerate() {
            if !self.discrete.line_connected[li]
                && self.eval.lines[li].tension_n == 0.0
                && o.series.is_empty()
            {
                continue;
            }
            let v = self.eval.lines[li].tension_n;
            o.series.push(t, v);
            let window = self
                .scenario
                .observers
                .lines
                .iter()
                .find(|w| w.line.0 == li);
            let stretch = window.and_then(|w| {
                self.discrete.bodies[w.chute.0]
                    .inflation
                    .map(|start| (start.line_stretch_time_s, w.snatch_window_s))
            });
            if let Some([(t0, v0), (t1, v1), (t2, v2)]) = o.series.last_three()
                && t0 < t1
                && t1 < t2
                && t1 != o.last_searched
            {
                // a located maximum exceeds its sampled one by less than the rise to it (0.8 of
                // it for a parabola through samples spaced within 4:1); 4 rises is the margin
                let bound = v1 + 4.0 * (v1 - v0.min(v2));
                if v1 >= v0 && v1 >= v2 && v1 > 0.0 {
                    o.last_searched = t1;
                    // the two steps around t1 must share today's discrete state and dense output
                    let searchable = o.could_raise(t1, bound, stretch)
                        && self.previous_dense.start_s() <= t0
                        && self.previous_dense.end_s() >= t1
                        && self.solver.dense().start_s() == t1
                        && self.last_event_s < t1;
                    let (tp, vp) = if searchable {
                        golden_max(
                            |tt| self.tension_between_samples(li, tt, &mut y, &mut dy),
                            t0,
                            t1,
                            v1,
                            t2,
                        )
                    } else {
                        (t1, v1)
                    };
                    o.offer_local_max(tp, vp, stretch);
                } else if v1 <= v0 && v1 <= v2 {
                    o.offer_local_min(t1, v1, stretch);
                }
            }
            if v > 0.0 || o.snatch.best.is_finite() {
                o.offer_sample(t, v, stretch);
            }
        }
        self.line_observers = line_observers;
        self.y_trial = y;
        self.f_trial = dy;
        self.observe_recontact();
    }

    /// Observer figures so far (the run need not be over).
    pub fn finish(self) -> RunOutput {
        let lines = self
            .scenario
            .lines
            .iter()
            .zip(&self.line_observers)
            .map(|(l, o)| {
                let (peak_n, peak_time_s) = o.overall.or_zero();
                let (snatch_peak_n, snatch_time_s) = o.snatch.or_zero();
                let (opening_peak_n, opening_time_s) = o.opening.or_none();
                LineLoads {
                    line: l.name.clone(),
                    peak_n,
                    peak_time_s,
                    snatch_peak_n,
                    snatch_time_s,
                    opening_peak_n,
                    opening_time_s,
                }
            })
            .collect();
        let clearances = self.recontact_summary();
        let deploys = self
            .scenario
            .observers
            .deploys
            .iter()
            .zip(&self.deploys)
            .map(|(b, d)| (self.scenario.bodies[b.0].name.clone(), d.clone()))
            .collect();
        let guidance = self.guidance_summary();
        RunOutput {
            end: self.end.clone().unwrap_or(EndReason::FinalTime),
            end_time_s: self.t,
            events: self.events,
            lines,
            deploys,
            clearances,
            touchdowns: self.touchdowns,
            steps: self.steps,
            rhs_evals: self.solver.stats.rhs_evals,
            guidance,
            separation: self.separation,
            history: self.history.map(|h| h.data),
        }
    }
}
