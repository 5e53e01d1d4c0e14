//! Observers: peak line loads (overall, snatch, opening), deploy conditions (recorded by `actions` at the detach) and the summary they make at the end (recontact is `recontact`).
//!
//! Line loads are located in continuous time: the tension is sampled at every accepted point,
//! and around each sampled local maximum the true maximum is found on the steps' continuous
//! extension (Brent's search over the two steps around it, on that line's tension alone), so a
//! peak does not depend on where the steps happened to end.
//!
//! Snatch and opening (after line stretch of the observed chute, `start_inflation`):
//! - the snatch peak is the largest tension inside the snatch window while the snatch is open;
//!   the snatch closes at the first of: the tension falling below half of its snatch peak, a
//!   local minimum at least 10 % below it (the trough before the canopy's drag builds), or the
//!   window's end;
//! - the opening peak is the largest local maximum after the snatch closed, and is NaN ("none")
//!   if there is none (a snatch in vacuum decays without another maximum).

use super::Simulation;
use super::dynamics::evaluate_line_tension;
use super::state::copy_node_slots;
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

/// How far the peak search narrows its bracket, as a fraction of the two steps it spans. A
/// smooth maximum is flat to second order, so the value found is within about `1e-8` of the
/// rise to it from the samples: far below the integration's own error. A bracket of `1e-6`
/// put the differences Brent compares (`1e-12` of the rise) at the noise floor of the node
/// placements the tension depends on, where its parabolic steps failed and golden sections
/// took over: 23 evaluations per search over the MSL runs.
const PEAK_BRACKET_FRACTION: f64 = 1e-4;

/// Maximum of `f` over `[a, c]` given an interior `b` with `f(b) >= f(a), f(c)`, by Brent's
/// method (parabolic interpolation safeguarded by golden sections; Brent, *Algorithms for
/// Minimization without Derivatives*, 1973, ch. 5) to a bracket of about
/// [`PEAK_BRACKET_FRACTION`] of `c - a`; returns the best point seen. A smooth peak takes 5-10
/// evaluations where golden sections alone took about 30.
fn brent_max(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, fb: f64, c: f64) -> (f64, f64) {
    const CGOLD: f64 = 0.381_966_011_250_105_1;
    // Brent's test stops with the bracket within about four times this
    let tol1 = 0.25 * PEAK_BRACKET_FRACTION * (c - a);
    let tol2 = 2.0 * tol1;
    let (mut lo, mut hi) = (a, c);
    // minimise -f: x the best point, w the second best, v the previous w
    let (mut x, mut w, mut v) = (b, b, b);
    let (mut fx, mut fw, mut fv) = (-fb, -fb, -fb);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if (x - m).abs() <= tol2 - 0.5 * (hi - lo) {
            break;
        }
        let mut parabolic = false;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_before = e;
            e = d;
            if p.abs() < (0.5 * q * e_before).abs() && p > q * (lo - x) && p < q * (hi - x) {
                d = p / q;
                let u = x + d;
                if u - lo < tol2 || hi - u < tol2 {
                    d = tol1.copysign(m - x);
                }
                parabolic = true;
            }
        }
        if !parabolic {
            e = if x >= m { lo - x } else { hi - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = -f(u);
        if fu <= fx {
            if u >= x {
                lo = x;
            } else {
                hi = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                lo = u;
            } else {
                hi = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, -fx)
}

impl Simulation {
    /// Tension of line `line` at time `t` inside the last two steps, from their continuous
    /// extensions (evaluated with the current discrete state).
    fn tension_between_samples(&mut self, line: usize, t: f64, y: &mut [f64]) -> f64 {
        let dense: &DenseStep = if t < self.previous_dense.end_s() {
            &self.previous_dense
        } else {
            self.solver.dense()
        };
        dense.state(t, y);
        copy_node_slots(&self.y, y, self.scenario.bodies.len());
        evaluate_line_tension(
            &self.scenario,
            &self.discrete,
            t,
            y,
            &mut self.side_eval,
            line,
        )
    }

    /// Updates observers from the evaluation at the current point.
    pub(super) fn observe(&mut self) {
        let t = self.t;
        let mut line_observers = std::mem::take(&mut self.line_observers);
        let mut y = std::mem::take(&mut self.y_trial);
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
                        brent_max(
                            |tt| self.tension_between_samples(li, tt, &mut y),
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

#[cfg(test)]
mod tests {
    use super::brent_max;

    #[test]
    fn brent_finds_a_smooth_peak_to_the_bracket_in_a_few_evaluations() {
        // a snatch-like pulse, peak at t = 0.0371 s, sampled at 0, 0.04, 0.1
        let peak = |t: f64| 3.0e4 * (-((t - 0.0371) / 0.02).powi(2)).exp();
        let mut calls = 0;
        let (tp, vp) = brent_max(
            |t| {
                calls += 1;
                peak(t)
            },
            0.0,
            0.04,
            peak(0.04),
            0.1,
        );
        // the bracket is 1e-4 of the span; the value is flat to second order there
        assert!((tp - 0.0371).abs() < 1e-4 * 0.1, "{tp}");
        assert!((vp / 3.0e4 - 1.0).abs() < 1e-8, "{vp}");
        assert!(calls <= 10, "{calls} evaluations");
    }

    #[test]
    fn brent_keeps_the_sampled_middle_when_it_is_the_maximum() {
        // a kink at the middle sample (a line going taut): nothing in the bracket beats it
        let (tp, vp) = brent_max(|t: f64| 1.0 - (t - 0.5).abs(), 0.0, 0.5, 1.0, 1.0);
        assert_eq!((tp, vp), (0.5, 1.0));
    }
}
