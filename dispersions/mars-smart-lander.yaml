# Monte Carlo dispersions for the Mars Smart Lander nominal case (scenarios/mars-smart-lander.yaml,
# after Queen & Raiszadeh, AIAA 2002-4617, "the paper").
#
# Each value is cited: docs/physics-reference.md#<id> is an entry of the physics reference (which
# names the original source), "data sheet" is docs/msl-scenario-data.md (with its own sources);
# anything else is marked `assumption:` with the reasoning. Where a source gives a +-range, it is
# read as a 3-sigma (99.7 %) limit and used as the clipping bounds unless said otherwise. Sigmas
# are kept modest so every run stays physical.
#
# Format (crates/canopy-dispersion docs): `path` is a dotted path into the scenario YAML
# (`[i]` indexes a sequence); `apply` is absolute (set), delta (add) or scale (multiply; on a
# sequence, every element by the one draw); `bounds` clip the draw. The optional aero scale keys
# (axial_scale, drag_scale, ...) and atmosphere.density_scale are absent from the scenario (their
# default is 1), so they are set with `apply: absolute` and the value drawn IS the factor.
scenario: ../scenarios/mars-smart-lander.yaml

parameters:
  # ---------------------------------------------------------------------------------------------
  # Entry state, 60 s before entry interface (paper: 5.65 km/s at -15.73 deg)
  # assumption: navigation delivery errors at the initial state. No published MSL-class covariance
  # is in the reference set (docs/physics-reference.md#mer-monte-carlo: MER used 2000
  # navigation-dispersed entry states per site, values not given). 1-sigma: radius 500 m, speed
  # 1 m/s, flight-path angle 0.05 deg (about a 0.15 deg 3-sigma entry corridor), heading 0.02 deg;
  # correlations: radius / flight-path angle +0.3 and speed / flight-path angle -0.2 (radial and
  # along-track errors couple through the orbit fit).
  # Off-diagonal terms: 0.3 x 500 x 0.05 = 7.5; -0.2 x 1 x 0.05 = -0.01.
  - path:
      - bodies.lander.initial.entry.radius_m
      - bodies.lander.initial.entry.speed_mps
      - bodies.lander.initial.entry.flight_path_deg
      - bodies.lander.initial.entry.heading_deg
    apply: delta
    distribution:
      type: multivariate_normal
      mean: [0.0, 0.0, 0.0, 0.0]
      covariance:
        - [250000.0, 0.0, 7.5, 0.0]
        - [0.0, 1.0, -0.01, 0.0]
        - [7.5, -0.01, 0.0025, 0.0]
        - [0.0, 0.0, 0.0, 0.0004]
  - path: bodies.lander.initial.entry.latitude_deg
    apply: delta
    # assumption: cross-track position 1-sigma ~0.6 km (0.01 deg at the 3396 km Mars radius,
    # docs/physics-reference.md#mars-shape)
    distribution: {type: normal, mean: 0.0, sigma: 0.01}
  - path: bodies.lander.initial.entry.longitude_deg
    apply: delta
    # assumption: down-track position 1-sigma ~1.2 km (0.02 deg), twice the cross-track, as usual
    # for an approach orbit determination
    distribution: {type: normal, mean: 0.0, sigma: 0.02}

  # ---------------------------------------------------------------------------------------------
  # Navigation knowledge errors of the entry guidance (guidance.navigation in the scenario): the
  # guidance flies on a navigated state, truth plus these (docs/entry-guidance-design.md §3).
  # assumption: no MSL navigation budget was found (design note §3, gap 4); the design note's
  # placeholders, per inertial axis: initial position 1 km, initial velocity 0.5 m/s,
  # accelerometer bias 50 micro-g (4.9e-4 m/s^2), each clipped at 3-sigma. Attitude
  # initialization error is not modelled (design note §3 names it the key sensitivity).
  - {path: "guidance.navigation.position_error_m[0]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 1000.0}, bounds: [-3000.0, 3000.0]}
  - {path: "guidance.navigation.position_error_m[1]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 1000.0}, bounds: [-3000.0, 3000.0]}
  - {path: "guidance.navigation.position_error_m[2]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 1000.0}, bounds: [-3000.0, 3000.0]}
  - {path: "guidance.navigation.velocity_error_mps[0]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 0.5}, bounds: [-1.5, 1.5]}
  - {path: "guidance.navigation.velocity_error_mps[1]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 0.5}, bounds: [-1.5, 1.5]}
  - {path: "guidance.navigation.velocity_error_mps[2]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 0.5}, bounds: [-1.5, 1.5]}
  - {path: "guidance.navigation.accel_bias_mps2[0]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 4.9e-4}, bounds: [-1.47e-3, 1.47e-3]}
  - {path: "guidance.navigation.accel_bias_mps2[1]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 4.9e-4}, bounds: [-1.47e-3, 1.47e-3]}
  - {path: "guidance.navigation.accel_bias_mps2[2]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 4.9e-4}, bounds: [-1.47e-3, 1.47e-3]}

  # ---------------------------------------------------------------------------------------------
  # Atmosphere
  - path: atmosphere.density_scale
    apply: absolute
    # docs/physics-reference.md#phoenix-flight: Phoenix saw density a few percent to 8 % below
    # prediction; 1-sigma 3 %, clipped at +-10 % (assumption: the whole-profile bias, separate from
    # the altitude perturbation below)
    distribution: {type: normal, mean: 1.0, sigma: 0.03}
    bounds: [0.9, 1.1]
  - path: atmosphere.density_perturbation
    # docs/physics-reference.md#mars-gram-sample: Mars-GRAM 2021a 1-sigma density perturbation
    # 0-100 km; data sheet 5.1: 110-130 km from the same sample output (35, 40, 45 %). sigma_scale
    # 0.4: Justh & Justus (NTRS 20090028811), the perturbation scale that matched observed
    # variability at MSL sites (docs/physics-reference.md#msl-site-scales).
    # assumption: vertical correlation length 8 km, about one density scale height (the profile's
    # density falls by e every ~9-11 km, data sheet 5.1); nodes every 10 km, linear in between.
    distribution:
      type: altitude_profile
      altitude_m: [0, 10000, 20000, 30000, 40000, 50000, 60000, 70000, 80000, 90000, 100000, 110000, 120000, 130000]
      sigma: [0.020, 0.023, 0.031, 0.041, 0.054, 0.072, 0.096, 0.127, 0.169, 0.225, 0.300, 0.350, 0.400, 0.450]
      correlation_length_m: 8000
      sigma_scale: 0.4
  # Winds: horizontal 1-sigma about 2 + 0.1 h[km] m/s (docs/physics-reference.md#mars-gram-winds);
  # wind scale 1.2 for MSL sites (Justh & Justus, docs/physics-reference.md#msl-site-scales). One
  # delta per wind node of the scenario (0, 10, 40, 130 km):
  # 1.2 x (2, 3, 6, 15) = 2.4, 3.6, 7.2, 18 m/s; independent between nodes and components
  # (assumption: the nodes are 10-90 km apart, beyond the wind correlation length).
  - {path: "atmosphere.wind.east_mps[0]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 2.4}}
  - {path: "atmosphere.wind.east_mps[1]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 3.6}}
  - {path: "atmosphere.wind.east_mps[2]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 7.2}}
  - {path: "atmosphere.wind.east_mps[3]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 18.0}}
  - {path: "atmosphere.wind.north_mps[0]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 2.4}}
  - {path: "atmosphere.wind.north_mps[1]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 3.6}}
  - {path: "atmosphere.wind.north_mps[2]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 7.2}}
  - {path: "atmosphere.wind.north_mps[3]", apply: delta, distribution: {type: normal, mean: 0.0, sigma: 18.0}}

  # ---------------------------------------------------------------------------------------------
  # Deployment timing
  # The flight computer commands the mortar at Mach 2.2 (paper) with a navigated-Mach error; the
  # mortar then fires after its delay (events.supersonic_mortar, nominal 0 s).
  - path: events.supersonic_mortar.trigger.above
    apply: absolute
    # assumption: command-to-fire latency of a pyrotechnic mortar, 0-0.3 s uniform (no published
    # MSL value in the reference set); a delay lowers the deploy Mach slightly
    distribution: {type: uniform, min: 0.0, max: 0.3}
  - path: events.supersonic_mortar_command.trigger.below
    apply: delta
    # assumption: navigated-Mach error of the deploy trigger, 1-sigma 0.02, clipped at 3-sigma
    distribution: {type: normal, mean: 0.0, sigma: 0.02}
    bounds: [-0.06, 0.06]
  - path: events.subsonic_deploy.trigger.below
    apply: delta
    # assumption: the same navigated-Mach error at the Mach 0.8 subsonic deploy (paper)
    distribution: {type: normal, mean: 0.0, sigma: 0.02}
    bounds: [-0.06, 0.06]
  - path: aero.supersonic_dgb.inflation.fill_constant
    apply: absolute
    # data sheet 4.4: n = 11 derived from ASPIRE SR03, "disperse 8-14"
    distribution: {type: triangular, min: 8.0, mode: 11.0, max: 14.0}
  - path: aero.subsonic_ringsail.inflation.fill_constant
    apply: absolute
    # data sheet 4.5: n = 7 for the subsonic ringsail, "disperse n 4-10"
    distribution: {type: triangular, min: 4.0, mode: 7.0, max: 10.0}
  - path: aero.supersonic_dgb.inflation.exponent
    apply: absolute
    # data sheet 4.4: k = 2, "disperse 1-3"; assumption: narrowed to 1.5-2.5 to keep the opening
    # load factor near the ~1.5 check value (data sheet 4.4)
    distribution: {type: triangular, min: 1.5, mode: 2.0, max: 2.5}
  - path: aero.supersonic_dgb.inflation.overshoot.peak_ratio
    apply: scale
    # assumption: 1-sigma 12 %, the spread (sample standard deviation) of the calibrated model's
    # errors on the three flights, 0 %, -24.3 % and -15.0 % (Mars 2020, ASPIRE SR02, SR03;
    # reports/validation/README.md). Centred on the Mars 2020 calibration; the model's mean
    # error on the two ASPIRE predictions, -20 %, is a bias this does not remove. Bounds: 3 sigma
    # above; below, 0.7 keeps peak_ratio above 1 (a supersonic DGB overshoots its steady drag).
    distribution: {type: normal, mean: 1.0, sigma: 0.12}
    bounds: [0.7, 1.36]
  - path: events.heatshield_jettison.trigger.above
    apply: delta
    # assumption: jettison 5 s after subsonic line stretch (scenario); sequencing jitter 1-sigma
    # 1 s, truncated at +-3 s so the jettison stays after the ~0.8 s subsonic fill
    distribution: {type: truncated_normal, mean: 0.0, sigma: 1.0, min: -3.0, max: 3.0}

  # ---------------------------------------------------------------------------------------------
  # Lines: paper values k 60000 / 47000 N/m, c 600 / 470 N s/m. assumption: stiffness 1-sigma
  # 10 % (textile modulus scatter), damping 20 % (poorly known, the paper gives one value),
  # unstretched length 1 % (rigging tolerance); each clipped at 3-sigma.
  - {path: lines.supersonic_riser.stiffness_n_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.10}, bounds: [0.7, 1.3]}
  - {path: lines.supersonic_riser.damping_n_s_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.20}, bounds: [0.4, 1.6]}
  - {path: lines.supersonic_riser.unstretched_length_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.01}, bounds: [0.97, 1.03]}
  - {path: lines.supersonic_bridle_1.stiffness_n_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.10}, bounds: [0.7, 1.3]}
  - {path: lines.supersonic_bridle_1.damping_n_s_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.20}, bounds: [0.4, 1.6]}
  - {path: lines.supersonic_bridle_1.unstretched_length_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.01}, bounds: [0.97, 1.03]}
  - {path: lines.supersonic_bridle_2.stiffness_n_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.10}, bounds: [0.7, 1.3]}
  - {path: lines.supersonic_bridle_2.damping_n_s_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.20}, bounds: [0.4, 1.6]}
  - {path: lines.supersonic_bridle_2.unstretched_length_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.01}, bounds: [0.97, 1.03]}
  - {path: lines.supersonic_bridle_3.stiffness_n_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.10}, bounds: [0.7, 1.3]}
  - {path: lines.supersonic_bridle_3.damping_n_s_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.20}, bounds: [0.4, 1.6]}
  - {path: lines.supersonic_bridle_3.unstretched_length_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.01}, bounds: [0.97, 1.03]}
  - {path: lines.subsonic_riser.stiffness_n_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.10}, bounds: [0.7, 1.3]}
  - {path: lines.subsonic_riser.damping_n_s_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.20}, bounds: [0.4, 1.6]}
  - {path: lines.subsonic_riser.unstretched_length_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.01}, bounds: [0.97, 1.03]}
  - {path: lines.subsonic_bridle_1.stiffness_n_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.10}, bounds: [0.7, 1.3]}
  - {path: lines.subsonic_bridle_1.damping_n_s_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.20}, bounds: [0.4, 1.6]}
  - {path: lines.subsonic_bridle_1.unstretched_length_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.01}, bounds: [0.97, 1.03]}
  - {path: lines.subsonic_bridle_2.stiffness_n_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.10}, bounds: [0.7, 1.3]}
  - {path: lines.subsonic_bridle_2.damping_n_s_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.20}, bounds: [0.4, 1.6]}
  - {path: lines.subsonic_bridle_2.unstretched_length_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.01}, bounds: [0.97, 1.03]}
  - {path: lines.subsonic_bridle_3.stiffness_n_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.10}, bounds: [0.7, 1.3]}
  - {path: lines.subsonic_bridle_3.damping_n_s_per_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.20}, bounds: [0.4, 1.6]}
  - {path: lines.subsonic_bridle_3.unstretched_length_m, apply: scale, distribution: {type: normal, mean: 1.0, sigma: 0.01}, bounds: [0.97, 1.03]}

  # ---------------------------------------------------------------------------------------------
  # Mass properties (masses only; inertias stay nominal)
  - path: parts.lander.mass_kg
    apply: scale
    # assumption: the wet lander (data sheet 1.1, derived from direct rover/EDL masses) is well
    # known; 1-sigma 1 % (propellant load and hardware scatter), clipped at 3-sigma
    distribution: {type: normal, mean: 1.0, sigma: 0.01}
    bounds: [0.97, 1.03]
  - path: parts.heatshield.mass_kg
    apply: scale
    # data sheet 1.1: heatshield mass is an assumption, "disperse +-15 %" (3-sigma here)
    distribution: {type: normal, mean: 1.0, sigma: 0.05}
    bounds: [0.85, 1.15]
  - path: parts.backshell.mass_kg
    apply: scale
    # data sheet 1.1: backshell mass is an assumption, "disperse +-15 %" (3-sigma here)
    distribution: {type: normal, mean: 1.0, sigma: 0.05}
    bounds: [0.85, 1.15]
  - path: parts.supersonic_pack.mass_kg
    apply: scale
    # data sheet 1.1: "about 100 pounds" (direct but rounded); assumption: 1-sigma 3 %
    distribution: {type: normal, mean: 1.0, sigma: 0.03}
    bounds: [0.91, 1.09]
  - path: parts.subsonic_pack.mass_kg
    apply: scale
    # data sheet 1.1: scaled from the DGB by D0^2 (assumption); 1-sigma 5 %
    distribution: {type: normal, mean: 1.0, sigma: 0.05}
    bounds: [0.85, 1.15]

  # ---------------------------------------------------------------------------------------------
  # Entry-vehicle aerodynamics (optional keys, default 1: absolute, the value is the factor)
  - path: aero.entry_vehicle.axial_scale
    apply: absolute
    # data sheet 2.2: "+-3-5 % on CA is a reasonable stand-in"; +-5 % as 3-sigma
    distribution: {type: normal, mean: 1.0, sigma: 0.017}
    bounds: [0.95, 1.05]
  - path: aero.entry_vehicle.normal_scale
    apply: absolute
    # assumption: the derived Newtonian C_N (data sheet 2.2) is less certain than C_A; 1-sigma 5 %
    distribution: {type: normal, mean: 1.0, sigma: 0.05}
    bounds: [0.85, 1.15]
  - path: aero.entry_vehicle.moment_scale
    apply: absolute
    # data sheet 2.2: trim dispersion "+-(0.5-1) deg"; with dCm/dalpha ~ -0.0015 k per deg (data
    # sheet 2.2) and Cm_nose ~ -0.055 at the -16 deg trim, a 3 % 1-sigma on Cm moves the trim by
    # about 0.5-1 deg at 3-sigma (derived, rough)
    distribution: {type: normal, mean: 1.0, sigma: 0.03}
    bounds: [0.91, 1.09]

  # ---------------------------------------------------------------------------------------------
  # Parachute drag (optional keys, default 1)
  - path: aero.supersonic_dgb.drag_scale
    apply: absolute
    # data sheet 4.2: "+-10 % on the supersonic CD" (3-sigma here); the flight subsonic CD was
    # 3.4 % above the model (Cruz et al. 2014, data sheet 4.2)
    distribution: {type: normal, mean: 1.0, sigma: 0.033}
    bounds: [0.9, 1.1]
  - path: aero.subsonic_ringsail.drag_scale
    apply: absolute
    # data sheet 4.2 / 4.5: +-5 % subsonic; assumption: +-10 % for an unflown ringsail
    # (Knacke-type C_D0 0.75-0.9 around the 0.78 used), 3-sigma
    distribution: {type: normal, mean: 1.0, sigma: 0.033}
    bounds: [0.9, 1.1]
