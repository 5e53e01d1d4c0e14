# Smoke-test dispersions for CI: a handful of parameters on the Mars Smart Lander case, for a
# 50-run campaign that exercises every apply mode and the main distribution types quickly.
# Values and sources as in dispersions/mars-smart-lander.yaml (see its comments).
scenario: ../scenarios/mars-smart-lander.yaml

parameters:
  - path: [bodies.lander.initial.entry.speed_mps, bodies.lander.initial.entry.flight_path_deg]
    apply: delta
    # assumption (as the full file): speed 1 m/s, flight-path angle 0.05 deg, uncorrelated
    distribution: {type: multivariate_normal, mean: [0.0, 0.0], covariance: [[1.0, 0.0], [0.0, 0.0025]]}
  - path: atmosphere.density_scale
    apply: absolute
    # docs/physics-reference.md#phoenix-flight: Phoenix density a few to 8 % below prediction;
    # 1-sigma 3 %
    distribution: {type: normal, mean: 1.0, sigma: 0.03}
    bounds: [0.9, 1.1]
  - path: atmosphere.density_perturbation
    # docs/physics-reference.md#mars-gram-sample: Mars-GRAM 2021a 1-sigma table; sigma_scale 0.4
    # (Justh & Justus, docs/physics-reference.md#msl-site-scales); assumption: 8 km
    distribution:
      type: altitude_profile
      altitude_m: [0, 10000, 20000, 30000, 40000, 50000, 60000, 70000, 80000, 90000, 100000]
      sigma: [0.020, 0.023, 0.031, 0.041, 0.054, 0.072, 0.096, 0.127, 0.169, 0.225, 0.300]
      correlation_length_m: 8000
      sigma_scale: 0.4
  - path: atmosphere.wind.east_mps
    apply: delta
    # 1-sigma 2 + 0.1 h[km] m/s (docs/physics-reference.md#mars-gram-winds) x wind scale 1.2
    # (docs/physics-reference.md#msl-site-scales) = 2.4 m/s at the ground; one offset for every
    # node (element-wise)
    distribution: {type: normal, mean: 0.0, sigma: 2.4}
  - path: events.supersonic_mortar_command.trigger.below
    apply: delta
    # assumption: deploy-trigger Mach error 1-sigma 0.02 (no mortar delay is modelled yet)
    distribution: {type: normal, mean: 0.0, sigma: 0.02}
    bounds: [-0.06, 0.06]
  - path: lines.supersonic_riser.stiffness_n_per_m
    apply: scale
    # assumption: textile stiffness scatter 10 % 1-sigma on the paper's 60000 N/m
    distribution: {type: normal, mean: 1.0, sigma: 0.10}
    bounds: [0.7, 1.3]
  - path: aero.supersonic_dgb.drag_scale
    apply: absolute
    # data sheet 4.2: +-10 % on the supersonic CD (3-sigma)
    distribution: {type: normal, mean: 1.0, sigma: 0.033}
    bounds: [0.9, 1.1]
