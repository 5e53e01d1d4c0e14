# Malformed on purpose (negative-weight): see tests/scenario/malformed.rs.
scenario: ../../../scenarios/single-chute-descent.yaml
parameters:
  - path: lines.riser.stiffness_n_per_m
    apply: scale
    distribution: {type: choice, values: [0.9, 1.1], weights: [1.0, -1.0]}
