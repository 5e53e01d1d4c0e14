//! A run's time history as the named, unit-tagged columns of `history.parquet` (what `canopy
//! sim` and `canopy replay` write, and what the Python package hands over as a table).

use canopy_parquet::Column;
use canopy_sim::History;

fn col(name: String, unit: &'static str, values: Vec<f64>) -> Column {
    Column { name, unit, values }
}

/// The history as named columns: time, then per body and per line.
pub fn columns(h: &History) -> Vec<Column> {
    let mut c = vec![col("time_s".into(), "s", h.time_s.clone())];
    for b in &h.bodies {
        let n = &b.name;
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            c.push(col(
                format!("{n}.position_{axis}_m"),
                "m",
                b.position_m.iter().map(|p| p[i]).collect(),
            ));
        }
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            c.push(col(
                format!("{n}.velocity_{axis}_mps"),
                "m/s",
                b.velocity_mps.iter().map(|p| p[i]).collect(),
            ));
        }
        for (i, axis) in ["w", "x", "y", "z"].iter().enumerate() {
            c.push(col(
                format!("{n}.attitude_{axis}"),
                "1",
                b.attitude.iter().map(|p| p[i]).collect(),
            ));
        }
        c.push(col(
            format!("{n}.latitude_deg"),
            "deg",
            b.latitude_rad.iter().map(|v| v.to_degrees()).collect(),
        ));
        c.push(col(
            format!("{n}.longitude_deg"),
            "deg",
            b.longitude_rad.iter().map(|v| v.to_degrees()).collect(),
        ));
        c.push(col(format!("{n}.altitude_m"), "m", b.altitude_m.clone()));
        c.push(col(
            format!("{n}.airspeed_mps"),
            "m/s",
            b.airspeed_mps.clone(),
        ));
        c.push(col(format!("{n}.mach"), "1", b.mach.clone()));
        c.push(col(
            format!("{n}.dynamic_pressure_pa"),
            "Pa",
            b.dynamic_pressure_pa.clone(),
        ));
        c.push(col(
            format!("{n}.alpha_deg"),
            "deg",
            b.alpha_rad.iter().map(|v| v.to_degrees()).collect(),
        ));
        c.push(col(
            format!("{n}.alpha_total_deg"),
            "deg",
            b.alpha_total_rad.iter().map(|v| v.to_degrees()).collect(),
        ));
        c.push(col(
            format!("{n}.aero_force_n"),
            "N",
            b.aero_force_n.clone(),
        ));
    }
    for l in &h.lines {
        c.push(col(
            format!("{}.tension_n", l.name),
            "N",
            l.tension_n.clone(),
        ));
        c.push(col(format!("{}.strain", l.name), "1", l.strain.clone()));
    }
    c
}
