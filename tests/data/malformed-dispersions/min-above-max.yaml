# Malformed on purpose (min-above-max): see tests/scenario/malformed.rs.
scenario: ../../../scenarios/single-chute-descent.yaml
parameters:
  - path: lines.riser.stiffness_n_per_m
    apply: scale
    distribution: {type: uniform, min: 1.2, max: 0.8}
