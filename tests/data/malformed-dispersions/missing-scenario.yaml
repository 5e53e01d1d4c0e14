# Malformed on purpose (missing-scenario): see tests/scenario/malformed.rs.
scenario: no-such-scenario.yaml
parameters:
  - path: lines.riser.stiffness_n_per_m
    apply: scale
    distribution: {type: normal, mean: 1.0, sigma: 0.1}
