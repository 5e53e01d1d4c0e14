//! Touchdown dispersion: covariance ellipses, impact speed, the primary body against the target.

use super::*;

/// The ellipses the report draws: 1, 2, 3 sigma (Mahalanobis radius) and the 99 % contour.
pub(crate) fn ellipse_levels() -> Vec<(String, f64)> {
    vec![
        ("1-sigma".into(), 1.0),
        ("2-sigma".into(), 2.0),
        ("3-sigma".into(), 3.0),
        ("99 %".into(), st::sigma_for_probability(0.99)),
    ]
}

/// Why points in the plane of `names` have no covariance ellipse, if they have none.
pub(crate) fn no_ellipse(x: &[f64], y: &[f64], names: [&str; 2]) -> Option<String> {
    if x.len() < 3 {
        return Some(format!(
            "{} touchdown {} too few for an ellipse (3 are needed)",
            x.len(),
            if x.len() == 1 { "is" } else { "are" }
        ));
    }
    let constant: Vec<&str> = [(x, names[0]), (y, names[1])]
        .iter()
        .filter(|(v, _)| st::is_noise_spread(v))
        .map(|(_, n)| *n)
        .collect();
    match constant.as_slice() {
        [a, b] => Some(format!(
            "every run touches down at the same point ({a} and {b} vary by numerical noise only): no ellipse"
        )),
        [a] => Some(format!(
            "{a} is the same in every run (its spread is numerical noise), so the points lie on a line and have no ellipse"
        )),
        _ if !st::is_nondegenerate(st::mean_cov2(x, y).1) => Some(format!(
            "{} and {} are perfectly correlated (the points lie on a line): no ellipse",
            names[0], names[1]
        )),
        _ => None,
    }
}

fn ellipses(x: &[f64], y: &[f64]) -> Vec<EllipseReport> {
    if no_ellipse(x, y, ["x", "y"]).is_some() {
        // a constant or perfectly correlated coordinate: no ellipse to draw or count in
        return Vec::new();
    }
    let (m, cov) = st::mean_cov2(x, y);
    ellipse_levels()
        .into_iter()
        .map(|(label, k)| {
            let e = st::Ellipse::new(m, cov, k);
            let inside = x
                .iter()
                .zip(y)
                .filter(|(a, b)| st::mahalanobis2([**a, **b], m, cov) <= k * k)
                .count();
            EllipseReport {
                label,
                k,
                probability: st::probability_for_sigma(k),
                semi_major: e.semi_major,
                semi_minor: e.semi_minor,
                angle_deg: e.angle_rad.to_degrees(),
                contained: inside as f64 / x.len() as f64,
            }
        })
        .collect()
}

/// The body the target applies to: the scenario's first body (the vehicle that lands).
pub(crate) fn primary_body(t: &Table) -> Option<String> {
    names_between(t, "touchdown.", ".speed_mps")
        .into_iter()
        .next()
}

pub(super) fn touchdown(input: &Input, t: &Table) -> Vec<TouchdownReport> {
    let primary = primary_body(t);
    names_between(t, "touchdown.", ".speed_mps")
        .into_iter()
        .filter(|b| !t.finite(&format!("touchdown.{b}.speed_mps")).is_empty())
        .map(|body| {
            let c = |s: &str| format!("touchdown.{body}.{s}");
            // the (run, x, y) triples are dropped as soon as they are split (24 bytes a run)
            let (dr, cr): (Vec<f64>, Vec<f64>) = t
                .pairs(&c("downrange_m"), &c("crossrange_m"))
                .into_iter()
                .map(|p| (p.1, p.2))
                .unzip();
            let (lon, lat): (Vec<f64>, Vec<f64>) = t
                .pairs(&c("longitude_deg"), &c("latitude_deg"))
                .into_iter()
                .map(|p| (p.1, p.2))
                .unzip();
            let target = match (&input.settings.target, Some(&body) == primary.as_ref()) {
                (Some(tg), true) if dr.len() >= 3 && tg.downrange_m.is_finite() => {
                    let (m, cov) = st::mean_cov2(&dr, &cr);
                    let mut miss: Vec<f64> = dr
                        .iter()
                        .zip(&cr)
                        .map(|(a, b)| (a - tg.downrange_m).hypot(b - tg.crossrange_m))
                        .collect();
                    miss.sort_by(f64::total_cmp);
                    let k99 = st::sigma_for_probability(0.99);
                    Some(TargetReport {
                        latitude_deg: tg.latitude_deg,
                        longitude_deg: tg.longitude_deg,
                        downrange_m: tg.downrange_m,
                        crossrange_m: tg.crossrange_m,
                        mean_miss_m: (m[0] - tg.downrange_m).hypot(m[1] - tg.crossrange_m),
                        median_miss_m: st::percentile(&miss, 50.0),
                        p90_miss_m: st::percentile(&miss, 90.0),
                        p99_miss_m: st::percentile(&miss, 99.0),
                        within: MISS_RADII_M
                            .iter()
                            .map(|r| MissCount {
                                radius_m: *r,
                                runs: miss.partition_point(|m| m <= r),
                                of: miss.len(),
                            })
                            .collect(),
                        inside_99: no_ellipse(&dr, &cr, ["x", "y"]).is_none().then(|| {
                            st::mahalanobis2([tg.downrange_m, tg.crossrange_m], m, cov) <= k99 * k99
                        }),
                    })
                }
                _ => None,
            };
            let flat = input.settings.flat_planet;
            TouchdownReport {
                no_ellipse: no_ellipse(&dr, &cr, ["downrange", "crossrange"]),
                n: t.finite(&c("speed_mps")).len(),
                speed_mps: stats(&t.finite(&c("speed_mps"))),
                downrange_m: stats(&dr),
                crossrange_m: stats(&cr),
                latitude_deg: stats(&lat),
                longitude_deg: stats(&lon),
                ellipses_m: ellipses(&dr, &cr),
                // a flat planet's latitude and longitude are a projection of x/y, not a place
                ellipses_deg: if flat { Vec::new() } else { ellipses(&lon, &lat) },
                target,
                body,
            }
        })
        .collect()
}
