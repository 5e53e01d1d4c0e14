//! Refused dispersion files, each located at file, line, column and field.

use super::*;

fn check_err(text: &str) -> ConfigError {
    match parse(text) {
        Err(e) => e,
        Ok(d) => d.check_against(&doc()).expect_err("expected an error"),
    }
}

#[test]
fn bad_sigma_names_file_line_column_and_field() {
    let text = "\
scenario: s.yaml
parameters:
  - {path: a.k, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.1}}
  - {path: a.n, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.1}}
  - {path: a.seq, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.1}}
  - path: a.seq2
    apply: scale
    distribution: {type: normal, mean: 1.0, sigma: -1}
";
    let e = check_err(text);
    assert_eq!(
        e.to_string(),
        "dispersions/x.yaml:8:52: parameters[3].distribution.sigma: must be > 0, got -1"
    );
}

#[test]
fn non_psd_covariance_is_refused() {
    let text = "scenario: s.yaml\nparameters:\n  - path: [a.k, a.n]\n    apply: delta\n    distribution:\n      type: multivariate_normal\n      mean: [0, 0]\n      covariance: [[1.0, 2.0], [2.0, 1.0]]\n";
    let e = check_err(text);
    assert_eq!(
        (e.line, e.column, e.path.as_str()),
        (8, 19, "parameters[0].distribution.covariance")
    );
    assert!(e.to_string().starts_with("dispersions/x.yaml:8:19: parameters[0].distribution.covariance: covariance is not positive semi-definite"), "{e}");
    // asymmetric
    let e = check_err(&text.replace("[[1.0, 2.0], [2.0, 1.0]]", "[[1.0, 0.2], [0.3, 1.0]]"));
    assert_eq!(e.path, "parameters[0].distribution.covariance[1][0]");
    assert_eq!((e.line, e.column), (8, 33));
    assert!(e.message.contains("symmetric"), "{e}");
}

#[test]
fn truncated_bounds_excluding_the_mean_are_refused() {
    let text = "scenario: s.yaml\nparameters:\n  - path: a.k\n    apply: absolute\n    distribution: {type: truncated_normal, mean: 5.0, sigma: 1.0, min: 6.0, max: 9.0}\n";
    let e = check_err(text);
    assert_eq!(
        e.to_string(),
        "dispersions/x.yaml:5:72: parameters[0].distribution.min: truncation bounds [6, 9] exclude the mean 5"
    );
}

#[test]
fn clip_bounds_excluding_the_mean_are_refused() {
    let text = "scenario: s.yaml\nparameters:\n  - path: a.k\n    apply: scale\n    distribution: {type: normal, mean: 1.0, sigma: 0.1}\n    bounds: [1.5, 2.0]\n";
    let e = check_err(text);
    assert_eq!(
        e.to_string(),
        "dispersions/x.yaml:6:13: parameters[0].bounds: bounds [1.5, 2] exclude the distribution's mean 1; nearly every draw would be clipped to one bound"
    );
    // per path for a multivariate entry: the second component's mean is outside its pair
    let mv = "scenario: s.yaml\nparameters:\n  - path: [a.k, a.n]\n    apply: delta\n    distribution: {type: multivariate_normal, mean: [0.0, 3.0], covariance: [[1.0, 0.0], [0.0, 1.0]]}\n    bounds: [[-1.0, 1.0], [-1.0, 1.0]]\n";
    let e = check_err(mv);
    assert_eq!(
        (e.path.as_str(), e.line, e.column),
        ("parameters[0].bounds[1]", 6, 27),
        "{e}"
    );
    // bounds around the mean are fine
    parse(&text.replace("[1.5, 2.0]", "[0.8, 1.2]")).unwrap();
}

#[test]
fn missing_path_is_located() {
    let text = "scenario: s.yaml\nparameters:\n  - path: a.k\n    apply: scale\n    distribution: {type: normal, mean: 1.0, sigma: 0.1}\n  - path: a.nothere\n    apply: delta\n    distribution: {type: normal, mean: 0.0, sigma: 1.0}\n";
    let e = check_err(text);
    assert_eq!(
        (e.line, e.column, e.path.as_str()),
        (6, 11, "parameters[1].path")
    );
    assert!(
        e.to_string().starts_with("dispersions/x.yaml:6:11: parameters[1].path: `a.nothere` is not set in the scenario; `apply: delta` needs a number there"),
        "{e}"
    );
    // absolute may create a final key, but not an intermediate one
    let e = check_err(&text.replace(
        "a.nothere\n    apply: delta",
        "a.nothere.x\n    apply: absolute",
    ));
    assert!(e.message.contains("no key `nothere` under `a`"), "{e}");
    // index past the end
    let e = check_err(&text.replace(
        "a.nothere\n    apply: delta",
        "'lines[2].stiffness'\n    apply: absolute",
    ));
    assert!(
        e.message.contains("index 2 is past the end of `lines`"),
        "{e}"
    );
    // apply() reports it too, as a string
    let d = parse(&text.replace("a.nothere", "a.missing")).unwrap();
    let err = d.apply(1, 1, &mut doc()).unwrap_err();
    assert!(
        err.starts_with("parameters[1] (a.missing): `a.missing` is not set in the scenario; `apply: delta` needs a number there"),
        "{err}"
    );
}

#[test]
fn other_validation_errors() {
    let base = |param: &str| format!("scenario: s.yaml\nparameters:\n  - {param}\n");
    let cases: &[(&str, &str, &str)] = &[
        (
            "{path: a.seq, apply: absolute, distribution: {type: normal, mean: 1, sigma: 1}}",
            "parameters[0].path",
            "is a sequence",
        ),
        (
            "{path: a.text, apply: scale, distribution: {type: normal, mean: 1, sigma: 1}}",
            "parameters[0].path",
            "holds text",
        ),
        (
            "{path: a.k, apply: scale, distribution: {type: uniform, min: 2, max: 1}}",
            "parameters[0].distribution.max",
            "must be greater than min",
        ),
        (
            "{path: a.k, apply: scale, distribution: {type: triangular, min: 0, mode: 3, max: 2}}",
            "parameters[0].distribution.mode",
            "within [min, max]",
        ),
        (
            "{path: a.k, apply: scale, distribution: {type: lognormal, mu: 0, sigma: 0}}",
            "parameters[0].distribution.sigma",
            "must be > 0",
        ),
        (
            "{path: a.k, apply: scale, distribution: {type: choice, values: [1, 2], weights: [1, -1]}}",
            "parameters[0].distribution.weights[1]",
            ">= 0",
        ),
        (
            "{path: a.k, apply: scale, distribution: {type: choice, values: [1, 2], weights: [0, 0]}}",
            "parameters[0].distribution.weights",
            "sum to more than 0",
        ),
        (
            "{path: a.k, apply: scale, distribution: {type: normal, mean: 1, sigma: 1}, bounds: [2, 1]}",
            "parameters[0].bounds",
            "ordered",
        ),
        (
            "{path: a.p, distribution: {type: altitude_profile, altitude_m: [0, 10, 5], sigma: [1, 1, 1], correlation_length_m: 5}}",
            "parameters[0].distribution.altitude_m[2]",
            "strictly increasing",
        ),
        (
            "{path: a.p, distribution: {type: altitude_profile, altitude_m: [0, 10], sigma: [1, -1], correlation_length_m: 5}}",
            "parameters[0].distribution.sigma[1]",
            ">= 0",
        ),
        (
            "{path: a.p, apply: delta, distribution: {type: altitude_profile, altitude_m: [0], sigma: [1], correlation_length_m: 5}}",
            "parameters[0].apply",
            "applied absolutely",
        ),
        (
            "{path: [a.k, a.n], apply: delta, distribution: {type: multivariate_normal, mean: [0, 0, 0], covariance: [[1,0,0],[0,1,0],[0,0,1]]}}",
            "parameters[0].path",
            "3 entries",
        ),
        (
            "{path: [a.k, a.n], apply: delta, distribution: {type: multivariate_normal, mean: [0, 0], covariance: [[1, 0]]}}",
            "parameters[0].distribution.covariance",
            "1 rows",
        ),
        (
            "{path: [a.k, a.n], apply: delta, distribution: {type: normal, mean: 0, sigma: 1}}",
            "parameters[0].path",
            "needs a multivariate_normal",
        ),
        (
            "{path: a.k, distribution: {type: normal, mean: 0, sigma: 1}}",
            "parameters[0]",
            "missing `apply`",
        ),
        (
            "{path: 'a..k', apply: delta, distribution: {type: normal, mean: 0, sigma: 1}}",
            "parameters[0].path",
            "bad path",
        ),
    ];
    for (param, path, fragment) in cases {
        let e = check_err(&base(param));
        assert_eq!(e.path, *path, "{param}: {e}");
        assert!(e.message.contains(fragment), "{param}: {e}");
        assert_eq!(e.line, 3, "{param}: {e}");
        assert!(e.column > 1, "{param}: {e}");
    }
    // duplicate path
    let e = check_err(
        "scenario: s.yaml\nparameters:\n  - {path: a.k, apply: scale, distribution: {type: normal, mean: 1, sigma: 1}}\n  - {path: a.k, apply: delta, distribution: {type: normal, mean: 0, sigma: 1}}\n",
    );
    assert_eq!((e.line, e.path.as_str()), (4, "parameters[1].path"));
    assert!(
        e.message.contains("already dispersed by parameters[0]"),
        "{e}"
    );
    // unknown fields, with serde's location
    let e = check_err(
        "scenario: s.yaml\nparameters:\n  - path: a.k\n    apply: scale\n    distribution: {type: normal, mean: 1, sigma: 1}\n    bound: [0, 2]\n",
    );
    assert!(e.message.contains("unknown field `bound`"), "{e}");
    assert_eq!((e.line, e.column), (6, 5), "{e}");
    let e = check_err("scenario: s.yaml\nparameters: []\nextra: 1\n");
    assert!(
        e.message.contains("unknown field `extra`") && e.line == 3,
        "{e}"
    );
}
