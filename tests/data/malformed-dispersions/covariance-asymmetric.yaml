# Malformed on purpose (covariance-asymmetric): see tests/scenario/malformed.rs.
scenario: ../../../scenarios/single-chute-descent.yaml
parameters:
  - path: [lines.riser.stiffness_n_per_m, lines.riser.damping_n_s_per_m]
    apply: scale
    distribution:
      type: multivariate_normal
      mean: [1.0, 1.0]
      covariance: [[0.01, 0.002], [0.003, 0.01]]
