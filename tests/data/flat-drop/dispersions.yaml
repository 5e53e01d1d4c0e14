# The flat vertical drop's dispersions: the mass, the fill constant and a small horizontal
# release speed (downrange varies; crossrange stays round-off), for tests/report/limits.rs.
scenario: scenario.yaml
parameters:
  - path: parts.article.mass_kg
    apply: absolute
    distribution: {type: normal, mean: 192.0, sigma: 1.0}
  - path: aero.dgb.inflation.fill_constant
    apply: absolute
    distribution: {type: triangular, min: 5.0, mode: 8.0, max: 11.0}
  - path: "bodies.article.initial.cartesian.velocity_mps[0]"
    apply: delta
    distribution: {type: normal, mean: 0.0, sigma: 2.0}
