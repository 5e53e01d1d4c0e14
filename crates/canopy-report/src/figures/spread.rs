//! Where the runs spread: the deployment conditions against the qualification box, and each
//! body's touchdown points with their covariance ellipses.

use super::{Writer, scatter};
use crate::ReportError;
use crate::analyse::{Table, ellipse_levels};
use crate::model::{DeployReport, TouchdownReport};
use canopy_plot::{Chart, Series, Style};
use canopy_stats as st;
use canopy_summary::Target;

/// Mach against dynamic pressure at every deployment, with each stated qualification box.
pub(super) fn deploy_box(
    w: &mut Writer,
    t: &Table,
    deploys: &[DeployReport],
) -> Result<(), ReportError> {
    if deploys.is_empty() {
        return Ok(());
    }
    let mut chart = Chart {
        title: "Deployment conditions: Mach against dynamic pressure".into(),
        x_label: "Mach at deployment".into(),
        y_label: "dynamic pressure at deployment (Pa)".into(),
        ..Default::default()
    };
    for d in deploys {
        let pts = t.pairs(
            &format!("deploy.{}.mach", d.body),
            &format!("deploy.{}.dynamic_pressure_pa", d.body),
        );
        chart.series.push(scatter(
            &d.body,
            &pts.iter().map(|p| p.1).collect::<Vec<_>>(),
            &pts.iter().map(|p| p.2).collect::<Vec<_>>(),
        ));
    }
    for d in deploys {
        if let Some(e) = &d.envelope {
            let (m, q) = (e.mach, e.dynamic_pressure_pa);
            chart.series.push(Series::line(
                &e.label,
                vec![m[0], m[1], m[1], m[0], m[0]],
                vec![q[0], q[0], q[1], q[1], q[0]],
            ));
        }
    }
    w.put(
        &chart,
        "deploy-box",
        "deploy",
        "Mach and dynamic pressure at each deployment, with the qualification box where the scenario states one.".into(),
    )
}

/// One body's touchdown points, in the local frame and in latitude and longitude; `target`
/// is marked when given (the primary body's).
pub(super) fn touchdown(
    w: &mut Writer,
    t: &Table,
    td: &TouchdownReport,
    target: Option<&Target>,
    flat_planet: bool,
) -> Result<(), ReportError> {
    let c = |s: &str| format!("touchdown.{}.{s}", td.body);
    // metres for a scatter within a kilometre of the origin, else kilometres
    let reach = [&td.downrange_m, &td.crossrange_m]
        .iter()
        .map(|s| s.min.abs().max(s.max.abs()))
        .fold(0.0, f64::max);
    let (local_scale, local_unit) = if reach < 1000.0 { (1.0, "m") } else { (1e-3, "km") };
    for (frame, xc, yc, scale, unit, xl, yl) in [
        (
            "local",
            c("downrange_m"),
            c("crossrange_m"),
            local_scale,
            local_unit,
            "downrange",
            "crossrange",
        ),
        (
            "latlon",
            c("longitude_deg"),
            c("latitude_deg"),
            1.0,
            "deg",
            "longitude",
            "latitude",
        ),
    ] {
        // a flat planet's latitude and longitude are only a projection of the plane
        if frame == "latlon" && flat_planet {
            continue;
        }
        let pts = t.pairs(&xc, &yc);
        if pts.len() < 3 {
            continue;
        }
        let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().map(|p| (p.1 * scale, p.2 * scale)).unzip();
        let (m, cov) = st::mean_cov2(&x, &y);
        let mut series = vec![scatter("touchdown", &x, &y)];
        let drawn = if frame == "local" {
            td.no_ellipse.is_none()
        } else {
            st::is_nondegenerate(cov)
        };
        if drawn {
            for (label, k) in ellipse_levels() {
                let (ex, ey) = st::Ellipse::new(m, cov, k).outline(120);
                series.push(Series::line(&format!("{label} ellipse"), ex, ey));
            }
        }
        series.push(Series::styled(
            "mean",
            vec![m[0]],
            vec![m[1]],
            Style::Marker,
        ));
        if let Some(tg) = target {
            let (tx, ty) = if frame == "local" {
                (tg.downrange_m * scale, tg.crossrange_m * scale)
            } else {
                (tg.longitude_deg, tg.latitude_deg)
            };
            if tx.is_finite() && ty.is_finite() {
                series.push(Series::styled("target", vec![tx], vec![ty], Style::Marker));
            }
        }
        // a map: equal distances drawn equal on both axes, so an ellipse shows its shape
        // (a degree of longitude is cos(latitude) of a degree of latitude)
        let aspect = if frame == "local" {
            1.0
        } else {
            1.0 / m[1].to_radians().cos().abs().max(0.05)
        };
        let chart = Chart {
            title: format!("{} touchdown points ({xl}/{yl})", td.body),
            x_label: format!("{xl} ({unit})"),
            y_label: format!("{yl} ({unit}), equal scales"),
            series,
            aspect: Some(aspect),
            ..Default::default()
        };
        let what = if frame == "local" {
            "downrange and crossrange from the touchdown reference"
        } else {
            "longitude and latitude"
        };
        w.put(
            &chart,
            &format!("touchdown-{}-{frame}", td.body),
            "touchdown",
            if drawn {
                format!("{} touchdown points in {what}, with the 1-, 2-, 3-sigma and 99 % ellipses of the sample covariance.", td.body)
            } else {
                format!("{} touchdown points in {what} (no ellipse: the points have no two-dimensional spread).", td.body)
            },
        )?;
    }
    Ok(())
}
