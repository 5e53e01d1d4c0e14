# Malformed on purpose (altitudes-not-increasing): see tests/scenario/malformed.rs.
scenario: ../../../scenarios/single-chute-descent.yaml
parameters:
  - path: atmosphere.density_perturbation
    distribution: {type: altitude_profile, altitude_m: [0, 5000, 4000], sigma: [0.02, 0.02, 0.02], correlation_length_m: 8000}
