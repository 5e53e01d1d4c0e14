//! Malformed scenarios under `tests/data/malformed/`: each is refused before any integration
//! with the expected `file:line:column: field: message`.

use super::repo;

/// (file stem, expected location and message after the file name)
pub const CASES: &[(&str, &str)] = &[
    ("negative-stiffness", ":34:24: lines.riser.stiffness_n_per_m: must be > 0, got -5"),
    ("unknown-field", ":34:5: lines.riser: unknown field `stifness_n_per_m`"),
    ("unknown-part", ":31:15: lines.riser.a.part: no part named `ghost`"),
    ("unknown-line-in-event", ":38:49: events.open.trigger.line: no line named `tether`"),
    ("negative-mass", ":17:14: parts.canopy.mass_kg: must be > 0, got -20"),
    ("inertia-not-positive-definite", ":18:20: parts.canopy.inertia_kg_m2: must be symmetric positive definite"),
    ("syntax-error", ":35:22: YAML syntax: while parsing a flow sequence"),
    ("wrong-type", ":33:27: lines.riser.unstretched_length_m: invalid type: string \"twenty\", expected f64"),
    ("duplicate-name", ":13:3: parts: duplicate name `payload`"),
    ("event-waits-on-itself", ":38:12: events.open.after: must name another existing event"),
    ("missing-csv", ":4:33: atmosphere.csv: cannot read"),
    ("nan-value", ":33:27: lines.riser.unstretched_length_m: must be a finite number, got NaN"),
    ("zero-length-line", ":33:27: lines.riser.unstretched_length_m: must be > 0, got 0"),
    ("non-monotonic-table", ":10:9: aero.dgb.cd: breakpoints must increase strictly"),
    ("no-initial-state", ":20:3: bodies: at least one body must have an initial state"),
    ("empty", ":1:1: the file is empty"),
    ("binary-garbage", ":1:1: not valid UTF-8 text"),
];

#[test]
fn the_valid_base_case_loads() {
    canopy_config::load_scenario(&repo("tests/data/valid-minimal.yaml")).unwrap();
}

#[test]
fn every_malformed_file_is_refused_with_its_location_and_reason() {
    let dir = repo("tests/data/malformed");
    let mut files: Vec<String> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    files.sort();
    // every file in the folder has an expectation, and every expectation a file
    let stems: Vec<String> = files.iter().map(|f| f.trim_end_matches(".yaml").to_string()).collect();
    let mut expected: Vec<String> = CASES.iter().map(|(s, _)| s.to_string()).collect();
    expected.sort();
    assert_eq!(stems, expected);
    for (stem, want) in CASES {
        let path = dir.join(format!("{stem}.yaml"));
        let err = canopy_config::load_scenario(&path).expect_err(stem).to_string();
        let want = format!("{}{want}", path.display());
        assert!(err.starts_with(&want), "{stem}:\n  got  {err}\n  want {want}...");
    }
}
