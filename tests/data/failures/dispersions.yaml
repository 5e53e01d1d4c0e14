# Dispersions shared by the failure-kind scenarios beside this file (each run names its scenario
# on the command line); a small density scatter so that runs differ. See tests/campaign/failures.rs.
scenario: non-finite.yaml
parameters:
  - path: atmosphere.density_kgpm3
    apply: scale
    distribution: {type: normal, mean: 1.0, sigma: 0.01}
