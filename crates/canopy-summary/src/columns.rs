//! Summary column names and units: one row per run, flat names with the unit as a suffix (and
//! in each field's `unit` metadata).

/// Run index (UInt64).
pub const RUN_ID: &str = "run_id";
/// `ok` or `failed` (text).
pub const STATUS: &str = "status";
/// The failure reason of a failed run (text, null when ok).
pub const ERROR: &str = "error";
/// Why an ok run ended: `event:<name>`, `all_landed` or `final_time` (text).
pub const END: &str = "end";
/// Simulated time at the end, s.
pub const END_TIME: &str = "end_time_s";
/// The `status` of a run that succeeded.
pub const STATUS_OK: &str = "ok";
/// The `status` of a run that failed.
pub const STATUS_FAILED: &str = "failed";
/// Prefix of the applied dispersion values: `in.<parameter path>`.
pub const INPUT_PREFIX: &str = "in.";
/// Prefix of a subset-simulation row's standard-normal coordinates: `u.<parameter path>`, one
/// beside each `in.` column.
pub const NORMAL_PREFIX: &str = "u.";
/// Subset simulation: the row's level (0: direct Monte Carlo), UInt64.
pub const SUBSET_LEVEL: &str = "subset.level";
/// Subset simulation: the row's chain within its level, UInt64.
pub const SUBSET_CHAIN: &str = "subset.chain";
/// Subset simulation: the row's step along its chain (0 at level 0), UInt64.
pub const SUBSET_STEP: &str = "subset.step";
/// Subset simulation: the threshold the row was conditioned on (-inf at level 0), in the
/// response's unit.
pub const SUBSET_THRESHOLD: &str = "subset.threshold";
/// Subset simulation: the row's response to the failure condition (> 0: failed).
pub const SUBSET_RESPONSE: &str = "subset.response";
/// Subset simulation: 1 when the chain moved to the row (its response is above the
/// threshold), 0 when the chain stayed where it was, UInt64.
pub const SUBSET_ACCEPTED: &str = "subset.accepted";

/// Fields per line: `line.<line>.<field>`, with units.
pub const LINE_FIELDS: [(&str, &str); 5] = [
    ("snatch_peak_n", "N"),
    ("snatch_time_s", "s"),
    ("opening_peak_n", "N"),
    ("opening_time_s", "s"),
    ("peak_n", "N"),
];
/// Fields per deployed body: `deploy.<body>.<field>`.
pub const DEPLOY_FIELDS: [(&str, &str); 4] = [
    ("time_s", "s"),
    ("mach", "1"),
    ("dynamic_pressure_pa", "Pa"),
    ("altitude_m", "m"),
];
/// Float fields per watched recontact pair (a body and a body or line):
/// `recontact.<a>.<b>.<field>`.
pub const RECONTACT_FIELDS: [(&str, &str); 3] = [
    ("min_clearance_m", "m"),
    ("time_s", "s"),
    ("relative_speed_mps", "m/s"),
];
/// Text field per watched pair: `body-body` or `body-line`.
pub const RECONTACT_KIND: &str = "kind";
/// Fields per body: `touchdown.<body>.<field>`.
pub const TOUCHDOWN_FIELDS: [(&str, &str); 6] = [
    ("latitude_deg", "deg"),
    ("longitude_deg", "deg"),
    ("downrange_m", "m"),
    ("crossrange_m", "m"),
    ("speed_mps", "m/s"),
    ("time_s", "s"),
];

/// Unit suffixes of scenario field names and the unit each stands for, longest first (a name
/// takes the first suffix it ends with). Every dimensional scenario field ends in one of these
/// (`docs/scenario-format.md`), so the unit of an `in.<path>` column follows from the path's
/// last segment; a field with none of them is dimensionless (`1`: scale factors, exponents,
/// coefficients, Mach).
pub const UNIT_SUFFIXES: [(&str, &str); 22] = [
    ("_n_s_per_m", "N s/m"),
    ("_n_per_m", "N/m"),
    ("_kg_m2", "kg m^2"),
    ("_jpkgk", "J/(kg K)"),
    ("_kgpm3", "kg/m^3"),
    ("_per_s", "1/s"),
    ("_radps", "rad/s"),
    ("_mps2", "m/s^2"),
    ("_dps", "deg/s"),
    ("_mps", "m/s"),
    ("_deg", "deg"),
    ("_rad", "rad"),
    ("_m2", "m^2"),
    ("_km", "km"),
    ("_kg", "kg"),
    ("_pa", "Pa"),
    ("_nm", "N m"),
    ("_hz", "Hz"),
    ("_k", "K"),
    ("_n", "N"),
    ("_m", "m"),
    ("_s", "s"),
];

/// The unit a field name's suffix stands for ([`UNIT_SUFFIXES`]); `None` when it has none.
/// A trailing index or profile altitude (`east_mps[2]`, `east_mps@1000m`) is ignored.
pub fn unit_of_name(name: &str) -> Option<&'static str> {
    let last = name.rsplit('.').next().unwrap_or(name);
    let last = last.split(['@', '[']).next().unwrap_or(last);
    UNIT_SUFFIXES
        .iter()
        .find(|(suffix, _)| last.len() > suffix.len() && last.ends_with(suffix))
        .map(|(_, unit)| *unit)
}

/// `in.<path>`: the value a dispersion applied.
pub fn input(path: &str) -> String {
    format!("{INPUT_PREFIX}{path}")
}

/// `line.<line>.<field>`.
pub fn line(line: &str, field: &str) -> String {
    format!("line.{line}.{field}")
}

/// `deploy.<body>.<field>`.
pub fn deploy(body: &str, field: &str) -> String {
    format!("deploy.{body}.{field}")
}

/// `recontact.<a>.<b>.<field>`.
pub fn recontact(a: &str, b: &str, field: &str) -> String {
    format!("recontact.{a}.{b}.{field}")
}

/// The touchdown field for the first body's distance from the report target, m.
pub const TOUCHDOWN_MISS: &str = "miss_m";

/// `touchdown.<body>.<field>`.
pub fn touchdown(body: &str, field: &str) -> String {
    format!("touchdown.{body}.{field}")
}

/// `event.<name>.time_s`.
pub fn event_time(name: &str) -> String {
    format!("event.{name}.time_s")
}

/// `event.<name>.by_backup`: 1 when the event's backup trigger fired it.
pub fn event_by_backup(name: &str) -> String {
    format!("event.{name}.by_backup")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_follow_the_last_segment_suffix() {
        assert_eq!(unit_of_name("lines.riser.stiffness_n_per_m"), Some("N/m"));
        assert_eq!(unit_of_name("lines.riser.damping_n_s_per_m"), Some("N s/m"));
        assert_eq!(unit_of_name("atmosphere.wind.east_mps[2]"), Some("m/s"));
        assert_eq!(unit_of_name("atmosphere.wind.east_mps@1000m"), Some("m/s"));
        assert_eq!(unit_of_name("parts.lander.mass_kg"), Some("kg"));
        assert_eq!(
            unit_of_name("parts.lander.inertia_kg_m2[0]"),
            Some("kg m^2")
        );
        assert_eq!(
            unit_of_name("atmosphere.surface_density_kgpm3"),
            Some("kg/m^3")
        );
        assert_eq!(
            unit_of_name("bodies.b.initial.entry.flight_path_deg"),
            Some("deg")
        );
        assert_eq!(unit_of_name("limits.max_wall_s"), Some("s"));
        assert_eq!(unit_of_name("controller.velocity_gain_per_s"), Some("1/s"));
        assert_eq!(unit_of_name("atmosphere.temperature_k"), Some("K"));
        // no suffix: dimensionless; a bare suffix is not a name
        assert_eq!(unit_of_name("aero.dgb.drag_scale"), None);
        assert_eq!(unit_of_name("limits.max_steps"), None);
        assert_eq!(unit_of_name("x._m"), None);
    }
}
