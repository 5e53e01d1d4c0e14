# Malformed on purpose (truncation-excludes-mean): see tests/scenario/malformed.rs.
scenario: ../../../scenarios/single-chute-descent.yaml
parameters:
  - path: lines.riser.stiffness_n_per_m
    apply: scale
    distribution: {type: truncated_normal, mean: 1.0, sigma: 0.1, min: 1.2, max: 1.5}
