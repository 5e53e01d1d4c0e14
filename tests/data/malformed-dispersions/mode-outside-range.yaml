# Malformed on purpose (mode-outside-range): see tests/scenario/malformed.rs.
scenario: ../../../scenarios/single-chute-descent.yaml
parameters:
  - path: lines.riser.stiffness_n_per_m
    apply: scale
    distribution: {type: triangular, min: 0.8, mode: 1.5, max: 1.2}
