//! The lander-separation altitude rule: the onboard guidance chooses the height at which the
//! lander leaves its parachute from the state it sees when the heatshield goes (paper: "at an
//! altitude determined by the onboard guidance", between 800 and 500 m above ground).
//!
//! The powered descent flies the descent-rate profile `v(h) = sqrt(v_td² + 2 a h)`
//! ([`super::TerminalDescentSpec`]). Separating at the height where that profile meets the
//! descent speed the lander will have there lets the engines start on their profile instead of
//! braking harder than it to catch up. Under a canopy near its terminal state the drag scales
//! with the square of the speed, so the speed the parachute settles to is the present speed
//! times `sqrt(g / a_sensed)` (drag equal to weight); the rule predicts that speed from the
//! navigated speed and the sensed acceleration, solves the profile for its height and clamps it
//! to the allowed band.

use super::TerminalDescentSpec;

/// What the rule saw and chose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeparationChoice {
    /// Descent speed predicted at separation, m/s.
    pub predicted_speed_mps: f64,
    /// Height the powered-descent profile needs for that speed, m (before clamping).
    pub profile_height_m: f64,
    /// Chosen separation height above ground, m.
    pub altitude_agl_m: f64,
}

/// The separation height, within `band_agl_m` (lowest, highest, m above ground), for a lander
/// moving at `speed_mps` with sensed (non-gravitational) acceleration `sensed_mps2` under local
/// gravity `gravity_mps2`, flying `descent`'s profile.
/// A sensed acceleration below gravity (the parachute not yet pulling its weight) predicts no
/// further slowing, so the present speed is used.
pub fn separation_altitude(
    band_agl_m: [f64; 2],
    descent: &TerminalDescentSpec,
    speed_mps: f64,
    sensed_mps2: f64,
    gravity_mps2: f64,
) -> SeparationChoice {
    let slowing = if sensed_mps2 > gravity_mps2 {
        (gravity_mps2 / sensed_mps2).sqrt()
    } else {
        1.0
    };
    let predicted = speed_mps * slowing;
    let v_td = descent.touchdown_speed_mps;
    let profile_height_m =
        (predicted * predicted - v_td * v_td).max(0.0) / (2.0 * descent.braking_accel_mps2);
    let [lo, hi] = band_agl_m;
    SeparationChoice {
        predicted_speed_mps: predicted,
        profile_height_m,
        altitude_agl_m: profile_height_m.clamp(lo, hi),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn descent() -> TerminalDescentSpec {
        TerminalDescentSpec {
            max_thrust_n: 28_800.0,
            touchdown_speed_mps: 1.5,
            braking_accel_mps2: 4.0,
            velocity_gain_per_s: 1.0,
            enabled: false,
        }
    }

    const RULE: [f64; 2] = [500.0, 800.0];

    #[test]
    fn the_profile_height_of_the_terminal_speed_inside_the_band() {
        // 144 m/s decelerating at 4 g_mars settles to 72 m/s: (72^2 - 1.5^2) / 8 = 647.7 m
        let g = 3.71;
        let c = separation_altitude(RULE, &descent(), 144.0, 4.0 * g, g);
        assert!((c.predicted_speed_mps - 72.0).abs() < 1e-12);
        let expect = (72.0_f64.powi(2) - 1.5_f64.powi(2)) / 8.0;
        assert!((c.profile_height_m - expect).abs() < 1e-9);
        assert_eq!(c.altitude_agl_m, c.profile_height_m);
    }

    #[test]
    fn clamped_to_the_band_and_no_slowing_below_one_g() {
        let g = 3.71;
        // fast and barely held: the present speed, far above the band's top
        let fast = separation_altitude(RULE, &descent(), 120.0, 0.5 * g, g);
        assert_eq!(fast.predicted_speed_mps, 120.0);
        assert_eq!(fast.altitude_agl_m, 800.0);
        // slow: the band's floor
        let slow = separation_altitude(RULE, &descent(), 50.0, g, g);
        assert_eq!(slow.altitude_agl_m, 500.0);
        assert!(slow.profile_height_m < 500.0);
    }
}
