# One payload under one parachute, with wind: the smallest useful canopy scenario.
#
# A 900 kg payload falling at 250 m/s, 8 km above the ground, fires a mortar that throws a
# packed disk-gap-band parachute aft at the Mars Smart Lander mortar speed. The lines go taut
# (line stretch: the snatch load), the canopy inflates (the opening load), and the pair descends
# through a wind profile to the ground. Run it with:
#
#   cargo run --release -- sim scenarios/single-chute-descent.yaml --out out/single
#
# Units are SI with the unit in each field name; angles are in degrees at this edge only.
# Values without a published source are marked `assumption:` with the reasoning.
name: single-chute-descent
description: Tutorial case - payload, mortar-deployed DGB parachute, wind, touchdown.

planet:
  model: mars                    # rotating J2 ellipsoid, IAU/MOLA constants (docs/physics-reference.md#mars-constants)
  ground_altitude_m: 0.0         # assumption: datum-level site, keeps altitudes easy to read

atmosphere:
  model: mars_default            # NASA Glenn Mars model below 50 km (docs/physics-reference.md#glenn-atmosphere)
  wind:                          # assumption: a 10-15 m/s westerly shear, within the Mars-GRAM
    altitude_m: [0.0, 2000.0, 5000.0, 10000.0]   # 1-sigma of 2 + 0.1 h[km] m/s
                                                 # (docs/physics-reference.md#mars-gram-winds)
    east_mps: [6.0, 10.0, 13.0, 15.0]
    north_mps: [0.0, 2.0, 3.0, 3.0]

aero:
  capsule:
    type: rigid
    # assumption: a 2.65 m, Pathfinder-sized blunt body; coefficients are rounded 70-degree
    # sphere-cone values (C_A ~ 1.0-1.7, stable C_m slope), adequate once the chute dominates
    reference_area_m2: 5.5
    reference_length_m: 2.65
    mach: [0.0, 0.8, 1.2, 2.0, 5.0]
    alpha_deg: [0.0, 10.0, 20.0, 40.0, 90.0, 180.0]
    ca: [[1.00, 0.98, 0.94, 0.80, 0.10, -0.80],
         [1.05, 1.03, 0.99, 0.84, 0.10, -0.85],
         [1.30, 1.28, 1.22, 1.04, 0.12, -1.00],
         [1.50, 1.47, 1.40, 1.20, 0.15, -1.10],
         [1.65, 1.62, 1.55, 1.32, 0.16, -1.20]]
    cn: [[0.0, 0.02, 0.04, 0.08, 0.30, 0.0],
         [0.0, 0.02, 0.04, 0.08, 0.30, 0.0],
         [0.0, 0.02, 0.04, 0.08, 0.30, 0.0],
         [0.0, 0.02, 0.04, 0.08, 0.30, 0.0],
         [0.0, 0.02, 0.04, 0.08, 0.30, 0.0]]
    cm: [[0.0, -0.020, -0.040, -0.070, -0.100, 0.0],
         [0.0, -0.020, -0.040, -0.070, -0.100, 0.0],
         [0.0, -0.020, -0.040, -0.070, -0.100, 0.0],
         [0.0, -0.020, -0.040, -0.070, -0.100, 0.0],
         [0.0, -0.020, -0.040, -0.070, -0.100, 0.0]]
    cmq: [-0.10, -0.10, -0.10, -0.10, -0.10]
  dgb:
    type: parachute
    # Viking-type disk-gap-band, 15 m nominal (assumption: sized for ~65 m/s descent of 900 kg)
    reference_area_m2: 176.7     # pi/4 D0^2
    diameter_m: 15.0
    cd:                          # subsonic C_D 0.6 rising to 0.5 supersonic (assumption, in the
      mach: [0.0, 0.6, 1.0, 2.0] # range of the MSL reconstruction C_D of 0.615-0.636, Cruz et al.)
      cd: [0.60, 0.62, 0.55, 0.45]
    cn:                          # assumption: restoring normal force, ~0.1 at 10 deg
      alpha_deg: [0.0, 10.0, 30.0, 90.0]
      cn: [0.0, 0.10, 0.25, 0.30]
    pressure_center_m: [-4.0, 0.0, 0.0]   # assumption: canopy pressure centre 3.2 m aft of its cg
    inflation:
      fill_constant: 8.0         # assumption: Knacke n for a DGB-like canopy (n 2.5-14 in
                                 # docs/physics-reference.md#inflation-law)
      exponent: 2.0              # assumption: drag area grows as the square of fill time

parts:
  payload:
    mass_kg: 900.0               # assumption: a small lander
    cm_m: [0.0, 0.0, 0.0]
    inertia_kg_m2: [600.0, 520.0, 520.0]
  chute_pack:
    mass_kg: 35.0                # assumption: canopy, lines and bag of a 15 m DGB
    cm_m: [-0.8, 0.0, 0.0]       # mortar tube on the aft face
    inertia_kg_m2: [400.0, 800.0, 800.0]   # assumption: inflated canopy, ~m (D/2)^2 scale

bodies:
  payload:
    parts: [payload, chute_pack]
    aero: capsule
    bounding_radius_m: 1.4
    touchdown_height_m: 1.0
    initial:
      geodetic:
        latitude_deg: 22.0
        longitude_deg: -48.0
        altitude_m: 8000.0
        speed_mps: 250.0
        flight_path_deg: -60.0
        heading_deg: 90.0
        velocity_frame: planet_relative
      attitude: {alpha_deg: 0.0, bank_deg: 0.0}
  chute:
    parts: [chute_pack]
    aero: dgb
    bounding_radius_m: 7.5
    shape: {kind: parachute, packed_radius_m: 0.3, canopy_radius_m: 7.5}   # assumption: 0.6 m bag

lines:
  riser:                         # suspension lines and riser as one spring-damper (as the paper)
    a: {part: payload, point_m: [-1.0, 0.0, 0.0]}
    b: {part: chute_pack, point_m: [-0.8, 0.0, 0.0]}
    unstretched_length_m: 25.0   # assumption: ~1.7 D0, Viking-type line-to-diameter ratio
    stiffness_n_per_m: 60000.0   # Queen & Raiszadeh (AIAA 2002-4617) vertical riser
    damping_n_s_per_m: 600.0     # Queen & Raiszadeh vertical riser

events:
  mortar_fire:
    trigger: {quantity: time, above: 1.0}
    actions:
      - detach:
          from: payload
          body: chute
          push: {axis: [-1.0, 0.0, 0.0], speed_mps: 36.576}   # paper's mortar speed
  line_stretch:
    after: mortar_fire
    trigger: {quantity: line_extension_m, line: riser, above: 0.0}
    actions:
      - start_inflation: chute
  # The long descent under the open canopy is integrated by the L-stable ROS34PW2 method: the
  # riser's stiff mode (~42 rad/s) holds Dormand-Prince to steps of ~0.04 s there, long after
  # it has damped out. The snatch and the opening (peak ~0.5 s after line stretch, ~0.7 s at the
  # dispersed fill constant of 11) stay with Dormand-Prince at the tolerances below; the switch
  # comes 2 s after line stretch, ~3x the slowest dispersed fill time. Velocities take a 3 cm/s
  # absolute tolerance there: the descent is drag-damped towards its terminal speed, so a
  # velocity error does not grow, and below it the steps are set by the rates and attitudes.
  # Measured on 200 dispersed runs
  # (`cargo run --release --example accuracy -- 200 1 tests/data/dispersions-test.yaml`):
  # loads and clearances as accurate as with Dormand-Prince throughout, touchdown points within
  # 0.025 m of 100x tighter, at 1 543 right-hand sides per run against 10 016 with Dormand-Prince
  # at rtol 1e-7 throughout; a field left out of set_integrator takes its default, not the
  # value below (docs/scenario-format.md#choosing-the-integrator).
  descent:
    after: line_stretch
    trigger: {quantity: time_since, event: line_stretch, above: 2.0}
    actions:
      - set_integrator: {method: ros34pw2, rtol: 1.0e-7, atol: 1.0e-3, atol_velocity_mps: 3.0e-2,
                         max_step_s: 1.0}

observers:
  lines:
    - {line: riser, chute: chute, snatch_window_s: 0.15}
  deploys: [chute]
  pairs: [[payload, chute]]

# Dormand-Prince at rtol 1e-6 through the snatch and the opening: the riser's going taut and
# slack are located (docs/physics-reference.md#line-model), so no step straddles the kink and
# this tolerance holds the loads to 0.032 % of 100x tighter on tests/data/dispersions-test.yaml
# and 0.13 % on dispersions/single-chute-descent.yaml (target 0.5 %), clearances to 0.013 m.
integrator: {method: dopri5, rtol: 1.0e-6, atol: 1.0e-5, max_step_s: 0.5}
limits: {final_time_s: 600.0}
