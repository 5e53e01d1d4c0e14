//! canopy-stats: the statistics a dispersion report quotes, on plain `f64` slices.
//!
//! - Percentiles by nearest rank (a real sample value, never interpolated: conservative at the
//!   tails, and the same definition `canopy check` applies to requirements), with
//!   distribution-free confidence intervals from order statistics.
//! - Exact binomial (Clopper-Pearson) intervals for event probabilities such as recontact.
//! - Sample covariance ellipses in two dimensions.
//! - Spearman rank correlation with average ranks for ties.
//! - Histograms and empirical CDFs.
//!
//! - The standard normal CDF and quantile (for subset simulation's normal space).
//!
//! The special functions (log-gamma, regularised incomplete beta and its inverse, the normal
//! quantile) are written here; the error function comes from `libm` (musl's, below 1 ulp), as
//! the normal tails need it to full relative precision. Otherwise only serde, to serialise
//! [`Summary`].

mod normal;

pub use normal::{normal_cdf, normal_pdf, normal_quantile, normal_sf};
use std::f64::consts::PI;

/// Natural log of the gamma function for `x > 0` (Lanczos, g = 7, 9 terms; relative error
/// below 1e-14 over the range used here).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // reflection keeps the series in its accurate range
        return (PI / (PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    let t = x + G + 0.5;
    0.5 * (2.0 * PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction of the incomplete beta function (modified Lentz).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    const EPS: f64 = 1e-15;
    // iterations grow like sqrt(max(a, b)); this bound covers a million runs
    const MAX_ITER: usize = 200_000;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    // one Lentz update with coefficient aa: the factor h is multiplied by
    let mut step = |aa: f64| {
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        d * c
    };
    for m in 1..=MAX_ITER {
        let m = m as f64;
        let m2 = 2.0 * m;
        h *= step(m * (b - m) * x / ((qam + m2) * (a + m2)));
        let del = step(-(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)));
        h *= del;
        if (del - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// Regularised incomplete beta function I_x(a, b) for a, b > 0 and x in [0, 1].
pub fn beta_inc(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = a * x.ln() + b * (1.0 - x).ln() - (ln_gamma(a) + ln_gamma(b) - ln_gamma(a + b));
    // the continued fraction converges fast only on the near side of the mean
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_cf(a, b, x) / a
    } else {
        1.0 - ln_front.exp() * beta_cf(b, a, 1.0 - x) / b
    }
}

/// The p-quantile of the Beta(a, b) distribution: the x with I_x(a, b) = p (bisection to the
/// last representable digit; I_x is monotone, so this always converges).
pub fn beta_quantile(a: f64, b: f64, p: f64) -> f64 {
    if p <= 0.0 {
        return 0.0;
    }
    if p >= 1.0 {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if beta_inc(a, b, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// P(X <= k) for X ~ Binomial(n, p).
pub fn binomial_cdf(k: u64, n: u64, p: f64) -> f64 {
    if k >= n {
        return 1.0;
    }
    if p <= 0.0 {
        return 1.0;
    }
    if p >= 1.0 {
        return 0.0;
    }
    beta_inc((n - k) as f64, k as f64 + 1.0, 1.0 - p)
}

/// Exact two-sided Clopper-Pearson interval for a binomial proportion: `k` events in `n`
/// trials, at `confidence` (0.95 for 95 %). Returns (lower, upper).
pub fn clopper_pearson(k: u64, n: u64, confidence: f64) -> (f64, f64) {
    assert!(k <= n && n > 0, "clopper_pearson needs 0 <= k <= n, n > 0");
    let alpha = 1.0 - confidence;
    let lo = if k == 0 {
        0.0
    } else {
        beta_quantile(k as f64, (n - k) as f64 + 1.0, alpha / 2.0)
    };
    let hi = if k == n {
        1.0
    } else {
        beta_quantile(k as f64 + 1.0, (n - k) as f64, 1.0 - alpha / 2.0)
    };
    (lo, hi)
}

/// Exact one-sided upper confidence bound on a binomial proportion (Clopper-Pearson): the
/// probability is below this at `confidence`. For k = 0 it is 1 - (1 - confidence)^(1/n).
pub fn binomial_upper_bound(k: u64, n: u64, confidence: f64) -> f64 {
    assert!(
        k <= n && n > 0,
        "binomial_upper_bound needs 0 <= k <= n, n > 0"
    );
    if k == n {
        1.0
    } else {
        beta_quantile(k as f64 + 1.0, (n - k) as f64, confidence)
    }
}

/// Nearest-rank percentile (`p` in percent) of ascending `sorted` values: the smallest sample
/// with at least p % of the sample at or below it. NaN for an empty slice.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[percentile_rank(sorted.len(), p) - 1]
}

/// The 1-based rank the nearest-rank `p`-th percentile of `n` samples takes.
pub fn percentile_rank(n: usize, p: f64) -> usize {
    // p n / 100 in that order, snapped to an integer it misses by rounding only: 99.9 % of
    // 1000 is rank 999, which (0.999 * 1000.0).ceil() would make 1000
    let x = p * n as f64 / 100.0;
    let r = if (x - x.round()).abs() <= 1e-9 * x.abs().max(1.0) {
        x.round()
    } else {
        x.ceil()
    };
    (r.max(1.0) as usize).min(n)
}

/// A distribution-free confidence interval for the `p`-th percentile of `n` samples, as
/// 1-based ranks (l, u) of the order statistics with P(X_(l) <= q_p <= X_(u)) >= confidence.
/// `None` on a side means the sample is too small to bound the percentile on that side.
pub fn percentile_rank_interval(
    n: usize,
    p: f64,
    confidence: f64,
) -> (Option<usize>, Option<usize>) {
    let n64 = n as u64;
    let q = p / 100.0;
    let tail = (1.0 - confidence) / 2.0;
    // P(X_(r) <= q_p) = P(B >= r) with B ~ Bin(n, q); lower rank: largest l with P(B < l) <= tail
    let cdf = |k: u64| binomial_cdf(k, n64, q);
    let lower = {
        // largest l in 1..=n with cdf(l - 1) <= tail; cdf is increasing in l
        let (mut lo, mut hi) = (0u64, n64); // invariant: answer in [lo, hi], lo = 0 means none
        while lo < hi {
            let mid = (lo + hi).div_ceil(2);
            if cdf(mid - 1) <= tail {
                lo = mid
            } else {
                hi = mid - 1
            }
        }
        (lo > 0).then_some(lo as usize)
    };
    let upper = {
        // smallest u in 1..=n with cdf(u - 1) >= 1 - tail; none if even cdf(n - 1) falls short
        if n == 0 || cdf(n64 - 1) < 1.0 - tail {
            None
        } else {
            let (mut lo, mut hi) = (1u64, n64);
            while lo < hi {
                let mid = (lo + hi) / 2;
                if cdf(mid - 1) >= 1.0 - tail {
                    hi = mid
                } else {
                    lo = mid + 1
                }
            }
            Some(lo as usize)
        }
    };
    (lower, upper)
}

/// Moments and percentiles of one column.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Finite values summarised.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n - 1).
    pub std: f64,
    /// Minimum.
    pub min: f64,
    /// 1st percentile.
    pub p1: f64,
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// 99.87th percentile (the one-sided 3-sigma level).
    pub p99_87: f64,
    /// Maximum.
    pub max: f64,
}

impl Summary {
    /// Summarises the finite values of `values` (NaN everywhere when there are none).
    pub fn of(values: &[f64]) -> Summary {
        let mut s: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        s.sort_by(f64::total_cmp);
        let (mean, std) = mean_std(&s);
        Summary {
            n: s.len(),
            mean,
            std,
            min: s.first().copied().unwrap_or(f64::NAN),
            p1: percentile(&s, 1.0),
            p50: percentile(&s, 50.0),
            p99: percentile(&s, 99.0),
            p99_87: percentile(&s, 99.87),
            max: s.last().copied().unwrap_or(f64::NAN),
        }
    }
}

/// Mean and sample standard deviation (two-pass; std NaN below two values).
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, f64::NAN);
    }
    let ss: f64 = v.iter().map(|x| (x - mean) * (x - mean)).sum();
    (mean, (ss / (n - 1.0)).sqrt())
}

/// Mean and sample covariance [[sxx, sxy], [sxy, syy]] of paired values.
pub fn mean_cov2(x: &[f64], y: &[f64]) -> ([f64; 2], [[f64; 2]; 2]) {
    let n = x.len().min(y.len());
    let nf = n as f64;
    let mx = x[..n].iter().sum::<f64>() / nf;
    let my = y[..n].iter().sum::<f64>() / nf;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (dx, dy) = (x[i] - mx, y[i] - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    let d = (nf - 1.0).max(1.0);
    ([mx, my], [[sxx / d, sxy / d], [sxy / d, syy / d]])
}

/// The Mahalanobis radius k whose ellipse holds probability `p` of a bivariate normal:
/// k = sqrt(-2 ln(1 - p)) (chi-square with two degrees of freedom).
pub fn sigma_for_probability(p: f64) -> f64 {
    (-2.0 * (1.0 - p).ln()).sqrt()
}

/// The probability a bivariate normal puts inside its k-sigma ellipse: 1 - exp(-k^2 / 2).
pub fn probability_for_sigma(k: f64) -> f64 {
    1.0 - (-0.5 * k * k).exp()
}

/// An ellipse {z : (z - c)^T S^-1 (z - c) <= k^2} of a 2x2 covariance S.
#[derive(Clone, Debug, PartialEq)]
pub struct Ellipse {
    /// Centre.
    pub center: [f64; 2],
    /// Semi-major axis (same unit as the data).
    pub semi_major: f64,
    /// Semi-minor axis.
    pub semi_minor: f64,
    /// Angle of the major axis from the first coordinate axis towards the second, rad.
    pub angle_rad: f64,
    /// Mahalanobis radius.
    pub k: f64,
}

impl Ellipse {
    /// The k-sigma ellipse of `cov` about `center` (principal axes of the symmetric 2x2 matrix).
    pub fn new(center: [f64; 2], cov: [[f64; 2]; 2], k: f64) -> Ellipse {
        let (a, b, d) = (cov[0][0], cov[0][1], cov[1][1]);
        let tr = 0.5 * (a + d);
        let disc = (0.25 * (a - d) * (a - d) + b * b).sqrt();
        let (l1, l2) = (tr + disc, (tr - disc).max(0.0));
        let angle_rad = 0.5 * (2.0 * b).atan2(a - d);
        Ellipse {
            center,
            semi_major: k * l1.max(0.0).sqrt(),
            semi_minor: k * l2.sqrt(),
            angle_rad,
            k,
        }
    }

    /// `n + 1` points around the ellipse (closed), for drawing.
    pub fn outline(&self, n: usize) -> (Vec<f64>, Vec<f64>) {
        let (s, c) = self.angle_rad.sin_cos();
        (0..=n)
            .map(|i| {
                let t = 2.0 * PI * i as f64 / n as f64;
                let (u, v) = (self.semi_major * t.cos(), self.semi_minor * t.sin());
                (
                    self.center[0] + c * u - s * v,
                    self.center[1] + s * u + c * v,
                )
            })
            .unzip()
    }
}

/// Relative spread at or below which a sample is constant, its spread numerical noise: a
/// millionth of its magnitude (or of 1 in its SI unit, for values near zero: a micrometre, a
/// micronewton). Round-off is ~1e-16 relative and an integrator's tolerance leaves ~1e-8 to
/// 1e-7 (the MSL campaign's recontact depths spread 4e-8 m over 1.05 m); a dispersed input
/// that moves an output by less than this moves it by nothing an analyst can use.
pub const NOISE_RELATIVE: f64 = 1e-6;

/// Whether the finite values of `v` spread no more than numerical noise ([`NOISE_RELATIVE`]):
/// such an output is constant, and a correlation or an ellipse of it would rank noise. An
/// empty sample is not constant (there is nothing to say).
pub fn is_noise_spread(v: &[f64]) -> bool {
    let mut finite = v.iter().copied().filter(|x| x.is_finite()).peekable();
    if finite.peek().is_none() {
        return false;
    }
    let (lo, hi, big) = finite.fold((f64::INFINITY, f64::NEG_INFINITY, 0.0_f64), |(lo, hi, big), x| {
        (lo.min(x), hi.max(x), big.max(x.abs()))
    });
    hi - lo <= NOISE_RELATIVE * big.max(1.0)
}

/// Whether a 2x2 covariance has a proper ellipse (both principal variances above zero, beyond
/// rounding): a constant coordinate or perfectly correlated coordinates have none.
pub fn is_nondegenerate(cov: [[f64; 2]; 2]) -> bool {
    let det = cov[0][0] * cov[1][1] - cov[0][1] * cov[1][0];
    det > 1e-12 * (cov[0][0] * cov[1][1]).abs() && cov[0][0] > 0.0 && cov[1][1] > 0.0
}

/// Squared Mahalanobis distance of `z` from `center` under `cov` (infinite if singular).
pub fn mahalanobis2(z: [f64; 2], center: [f64; 2], cov: [[f64; 2]; 2]) -> f64 {
    let det = cov[0][0] * cov[1][1] - cov[0][1] * cov[1][0];
    if det <= 0.0 {
        return f64::INFINITY;
    }
    let (dx, dy) = (z[0] - center[0], z[1] - center[1]);
    (cov[1][1] * dx * dx - 2.0 * cov[0][1] * dx * dy + cov[0][0] * dy * dy) / det
}

/// Ranks 1..=n of `v`, ties sharing their average rank.
pub fn ranks(v: &[f64]) -> Vec<f64> {
    // (value, index) pairs sorted in place: several times faster at 10^6 values than sorting
    // indices that look their values up (each lookup a cache miss); the index breaks ties, so
    // the order, and every rank, is that of a stable sort of the indices by value
    let mut s: Vec<(f64, usize)> = v.iter().copied().zip(0..).collect();
    s.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < s.len() {
        let mut j = i;
        while j + 1 < s.len() && s[j + 1].0 == s[i].0 {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0 + 1.0;
        for &(_, k) in &s[i..=j] {
            r[k] = avg;
        }
        i = j + 1;
    }
    r
}

/// Pearson correlation (NaN when either side has no spread).
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let (_, c) = mean_cov2(x, y);
    let den = (c[0][0] * c[1][1]).sqrt();
    if den > 0.0 { c[0][1] / den } else { f64::NAN }
}

/// Spearman rank correlation of paired values, over the pairs where both are finite.
pub fn spearman(x: &[f64], y: &[f64]) -> f64 {
    let (a, b): (Vec<f64>, Vec<f64>) = x
        .iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .unzip();
    if a.len() < 3 {
        return f64::NAN;
    }
    pearson(&ranks(&a), &ranks(&b))
}

/// The |rho| above which a rank correlation of `n` pairs differs from zero at about 95 %
/// (normal approximation, 1.96 / sqrt(n - 1)).
pub fn spearman_threshold(n: usize) -> f64 {
    1.96 / ((n as f64 - 1.0).max(1.0)).sqrt()
}

/// Equal-width histogram.
#[derive(Clone, Debug, PartialEq)]
pub struct Histogram {
    /// Bin edges, `counts.len() + 1` of them.
    pub edges: Vec<f64>,
    /// Samples per bin (the last bin includes its upper edge).
    pub counts: Vec<u64>,
}

/// Histogram of the finite values, with the bin count from the Freedman-Diaconis rule clamped
/// to [8, 60] (a constant sample gets one bin of width 1 around it).
pub fn histogram(values: &[f64]) -> Histogram {
    let mut s: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        return Histogram {
            edges: vec![0.0, 1.0],
            counts: vec![0],
        };
    }
    let (lo, hi) = (s[0], s[s.len() - 1]);
    if hi <= lo {
        return Histogram {
            edges: vec![lo - 0.5, lo + 0.5],
            counts: vec![s.len() as u64],
        };
    }
    let iqr = percentile(&s, 75.0) - percentile(&s, 25.0);
    let fd = if iqr > 0.0 {
        ((hi - lo) / (2.0 * iqr / (s.len() as f64).cbrt())).ceil()
    } else {
        8.0
    };
    let bins = (fd as usize).clamp(8, 60);
    let w = (hi - lo) / bins as f64;
    let edges: Vec<f64> = (0..=bins).map(|i| lo + w * i as f64).collect();
    let mut counts = vec![0u64; bins];
    for v in s {
        let i = (((v - lo) / w) as usize).min(bins - 1);
        counts[i] += 1;
    }
    Histogram { edges, counts }
}

/// Empirical CDF of the finite values as a staircase: (x, F) points with F stepping by 1/n.
pub fn ecdf(values: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut s: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    s.sort_by(f64::total_cmp);
    let n = s.len() as f64;
    let mut x = Vec::with_capacity(2 * s.len());
    let mut f = Vec::with_capacity(2 * s.len());
    for (i, v) in s.iter().enumerate() {
        x.push(*v);
        f.push(i as f64 / n);
        x.push(*v);
        f.push((i + 1) as f64 / n);
    }
    (x, f)
}

#[cfg(test)]
mod tests {

    #[test]
    fn a_spread_of_numerical_noise_is_constant_and_a_real_one_is_not() {
        assert!(is_noise_spread(&[1e-15, -8e-16, 3e-16]));
        assert!(is_noise_spread(&[-1.05, -1.049_999_96, -1.049_999_99]));
        assert!(is_noise_spread(&[2.5e5, 2.5e5 + 0.1]));
        assert!(!is_noise_spread(&[2.5e5, 2.5e5 + 1.0]));
        assert!(!is_noise_spread(&[0.0, 1e-5]));
        assert!(!is_noise_spread(&[f64::NAN]));
        assert!(is_noise_spread(&[3.0, f64::NAN, 3.0]));
    }

    use super::*;

    #[test]
    fn ln_gamma_matches_factorials() {
        let mut f = 1.0_f64;
        for n in 1..30u32 {
            // Gamma(n + 1) = n!
            f *= n as f64;
            assert!(
                (ln_gamma(n as f64 + 1.0) - f.ln()).abs() < 1e-12 * f.ln().max(1.0),
                "n = {n}"
            );
        }
        // Gamma(1/2) = sqrt(pi)
        assert!((ln_gamma(0.5) - 0.5 * PI.ln()).abs() < 1e-14);
    }

    #[test]
    fn ranks_share_the_average_of_ties() {
        // each rank by its definition: 1 + (values below) + (other values equal) / 2
        let v = [3.0, 1.0, 3.0, 2.0, -0.0, 0.0, 3.0, 1.0, -7.5, 2.0];
        let expected: Vec<f64> = v
            .iter()
            .map(|x| {
                let below = v.iter().filter(|y| *y < x).count() as f64;
                let equal = v.iter().filter(|y| *y == x).count() as f64;
                1.0 + below + (equal - 1.0) / 2.0
            })
            .collect();
        assert_eq!(ranks(&v), expected);
        assert_eq!(ranks(&[]), Vec::<f64>::new());
    }
}

#[cfg(test)]
mod crosscheck;
