# Malformed on purpose (sigma-not-positive): see tests/scenario/malformed.rs.
scenario: ../../../scenarios/single-chute-descent.yaml
parameters:
  - path: lines.riser.stiffness_n_per_m
    apply: scale
    distribution: {type: normal, mean: 1.0, sigma: -0.1}
