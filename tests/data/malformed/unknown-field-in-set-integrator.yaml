# Malformed on purpose (unknown-field-in-set-integrator): see tests/scenario/malformed.rs.
name: base
planet: {model: flat, gravity_mps2: 3.71}
atmosphere: {model: constant, density_kgpm3: 0.01, speed_of_sound_mps: 230.0}
aero:
  dgb:
    type: parachute
    reference_area_m2: 100.0
    diameter_m: 11.3
    cd: {mach: [0.0, 1.0], cd: [0.6, 0.6]}
    inflation: {fill_time_s: 1.0, exponent: 2.0}
parts:
  payload:
    mass_kg: 500.0
    inertia_kg_m2: [300.0, 300.0, 300.0]
  canopy:
    mass_kg: 20.0
    inertia_kg_m2: [100.0, 100.0, 100.0]
bodies:
  payload:
    parts: [payload]
    initial:
      cartesian: {position_m: [0.0, 0.0, 3000.0], velocity_mps: [0.0, 0.0, -60.0]}
  canopy:
    parts: [canopy]
    aero: dgb
    initial:
      cartesian: {position_m: [0.0, 0.0, 3020.0], velocity_mps: [0.0, 0.0, -60.0]}
lines:
  riser:
    a: {part: payload}
    b: {part: canopy}
    unstretched_length_m: 20.0
    stiffness_n_per_m: 60000.0
    damping_n_s_per_m: 600.0
events:
  open:
    trigger: {quantity: time, above: 0.0}
    actions:
      - start_inflation: canopy
      - set_integrator: {method: dopri5, rtol: 1.0e-7, atol: 1.0e-3, max_stp_s: 0.1}
