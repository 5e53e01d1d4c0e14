# A vertical drop on a flat planet (the walkthrough's drop test released falling straight
# down): nothing moves it sideways, so its crossrange is round-off, for the report's tests of
# statistics that know their limits (tests/report/limits.rs).
# A drop test over Earth: a 200 kg test article released from an aircraft at 3000 m throws out
# a packed 10 m disk-gap-band parachute with a mortar; the riser goes taut (the snatch), the
# canopy inflates (the opening load), and the pair descends to the ground.
#
# Units are SI with the unit in each field name; angles are in degrees (`_deg`) at this edge
# only. Each value names its source (docs/scenario-format.md#sources-of-the-example-values),
# is derived from named values, or is marked `assumption:` with the reasoning. Every field is
# documented in docs/scenario-format.md.
name: flat-vertical-drop
description: 200 kg test article, mortar-deployed 10 m disk-gap-band, over Earth.

planet:
  model: flat                    # x east, y north, z up (assumption: a low drop, Earth's curvature and rotation negligible)
  gravity_mps2: 9.80665          # standard gravity, US Standard Atmosphere 1976
  ground_altitude_m: 0.0         # assumption: a drop zone at sea level

atmosphere:
  model: exponential
  surface_density_kgpm3: 1.225   # US Standard Atmosphere 1976, sea level
  scale_height_m: 10066.0        # derived: 3000 / ln(1.225 / 0.9093), the same table's density at 3000 m
  speed_of_sound_mps: 340.3      # US Standard Atmosphere 1976, sea level (assumption: held constant)

aero:
  dgb:
    type: parachute
    reference_area_m2: 78.54     # derived: pi/4 D0^2
    diameter_m: 10.0             # assumption: sized for about 8 m/s at touchdown, sqrt(2 m g / (rho C_D S0))
    cd: {mach: [0.0, 0.5], cd: [0.615, 0.615]}   # MSL's DGB, pre-flight subsonic C_D (Cruz et al. 2014)
    pressure_center_m: [-2.5, 0.0, 0.0]   # assumption: 2 m behind the canopy's cg, so it trails its riser (docs/parachute-dynamics.md)
    inflation:
      fill_constant: 8.0         # assumption: inside the Knacke range n = 2.5-14
      exponent: 2.0              # assumption: drag area grows as the square of time

parts:
  article:
    mass_kg: 192.0               # assumption: the test article without its parachute
    inertia_kg_m2: [24.0, 28.0, 28.0]   # derived: solid cylinder 1 m long and 1 m across (assumption: its shape)
  pack:
    mass_kg: 8.0                 # assumption: canopy, lines and bag of a 10 m DGB
    cm_m: [-0.5, 0.0, 0.0]       # the mortar tube on the aft face
    inertia_kg_m2: [100.0, 50.0, 50.0]  # derived: a thin 5 m-radius disk (assumption: the open canopy's mass spread over it)

bodies:
  article:
    parts: [article, pack]       # the pack rides on the article until the mortar fires
    bounding_radius_m: 0.71      # derived: the sphere about the cylinder's centre that encloses it
    touchdown_height_m: 0.5      # the cylinder's half length: its centre of mass above the ground at contact
    initial:
      cartesian: {position_m: [0.0, 0.0, 3000.0], velocity_mps: [0.0, 0.0, -40.0]}  # released falling straight down at 40 m/s
      attitude: {quaternion: [0.7071067811865476, 0.0, 0.7071067811865476, 0.0]}  # nose (+x) straight down
  chute:
    parts: [pack]                # created by the mortar's detach below
    aero: dgb
    shape: {kind: parachute, packed_radius_m: 0.2, canopy_radius_m: 5.0}   # assumption: a 0.4 m bag; D0 / 2

lines:
  riser:
    a: {part: article, point_m: [-0.5, 0.0, 0.0]}
    b: {part: pack, point_m: [-0.5, 0.0, 0.0]}
    unstretched_length_m: 15.0   # assumption: 1.5 D0
    stiffness_n_per_m: 20000.0   # assumption: a lighter riser than the paper's 60 000 N/m
    damping_n_s_per_m: 200.0     # derived: the paper's c/k = 0.01 s (Queen & Raiszadeh 2002)

events:
  mortar_fire:
    trigger: {quantity: time, above: 1.0}
    actions:
      # assumption: a small mortar, 15 m/s (the Mars Smart Lander's throws its pack at 36.6 m/s)
      - detach: {from: article, body: chute, push: {axis: [-1.0, 0.0, 0.0], speed_mps: 15.0}}
  line_stretch:
    after: mortar_fire
    trigger: {quantity: line_extension_m, line: riser, above: 0.0}
    actions:
      - start_inflation: chute

observers:
  lines: [{line: riser, chute: chute, snatch_window_s: 0.15}]
  deploys: [chute]

requirements:
  - {column: "line.riser.peak_n", max: 12000.0}                        # assumption: the riser's rated load
  - {column: "touchdown.article.speed_mps", percentile: 99, max: 10.0}  # assumption: what the article survives

# the tutorial's tolerances (scenarios/single-chute-descent.yaml); see
# docs/scenario-format.md#choosing-the-integrator for checking them on a vehicle of your own
integrator: {method: dopri5, rtol: 1.0e-6, atol: 1.0e-5, max_step_s: 0.5}
limits: {final_time_s: 900.0}    # assumption: well past the descent (3000 m at about 8 m/s)
