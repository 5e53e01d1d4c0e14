//! What an integration runs with: the method, its tolerances and step limits, and the absolute
//! tolerances by kind of state.

/// Tolerances and step limits of an error-controlled method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// Relative tolerance (velocities, attitudes, rates).
    pub rtol: f64,
    /// Absolute tolerance, in SI units of each state component.
    pub atol: f64,
    /// First step, s.
    pub initial_step_s: f64,
    /// Smallest step before the run fails, s.
    pub min_step_s: f64,
    /// Largest step, s.
    pub max_step_s: f64,
}

impl Adaptive {
    /// Its rtol and atol divided by `factor`, the step limits kept.
    fn tightened(self, factor: f64) -> Adaptive {
        Adaptive {
            rtol: self.rtol / factor,
            atol: self.atol / factor,
            ..self
        }
    }
}

impl Default for Adaptive {
    fn default() -> Self {
        Adaptive {
            rtol: 1e-8,
            atol: 1e-6,
            initial_step_s: 1e-3,
            min_step_s: 1e-10,
            max_step_s: 1.0,
        }
    }
}

/// Integration method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Dormand-Prince 5(4) with error control.
    DormandPrince(Adaptive),
    /// ROS34PW2 Rosenbrock-W 3(2) with error control (L-stable: its step is not held to the
    /// lines' stiff modes).
    RosenbrockW(Adaptive),
    /// Classical fourth-order Runge-Kutta with error control by an embedded third-order
    /// solution that uses the next step's first stage (FSAL): four right-hand sides a step,
    /// where Dormand-Prince takes six, for a stability region of about the same reach along
    /// lightly damped oscillatory modes (`rk43`).
    Rk43(Adaptive),
    /// Classical fourth-order Runge-Kutta at a fixed step.
    Rk4 {
        /// Step, s.
        step_s: f64,
    },
}

impl Default for Method {
    fn default() -> Self {
        Method::DormandPrince(Adaptive::default())
    }
}

impl Method {
    /// The method `factor` times tighter: rtol and atol divided by it; RK4's fixed step by its
    /// fourth root, which divides its error by about `factor`.
    pub fn tightened(self, factor: f64) -> Method {
        match self {
            Method::DormandPrince(a) => Method::DormandPrince(a.tightened(factor)),
            Method::RosenbrockW(a) => Method::RosenbrockW(a.tightened(factor)),
            Method::Rk43(a) => Method::Rk43(a.tightened(factor)),
            Method::Rk4 { step_s } => Method::Rk4 {
                step_s: step_s / factor.powf(0.25),
            },
        }
    }

    /// The tolerances and step limits of an error-controlled method (none for a fixed step).
    pub fn adaptive(&self) -> Option<&Adaptive> {
        match self {
            Method::DormandPrince(a) | Method::RosenbrockW(a) | Method::Rk43(a) => Some(a),
            Method::Rk4 { .. } => None,
        }
    }
}

/// Absolute tolerances of the adaptive method by kind of state, in SI units of each kind.
///
/// Positions are planet-centred (~3.4e6 m), so they carry no relative tolerance and this is
/// their whole tolerance; the other kinds add `rtol` times their magnitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AbsoluteTolerances {
    /// Centre-of-mass position, m.
    pub position_m: f64,
    /// Centre-of-mass velocity, m/s.
    pub velocity_mps: f64,
    /// Attitude quaternion components (dimensionless; 1e-6 is about 2e-6 rad).
    pub attitude: f64,
    /// Body rates, rad/s.
    pub rate_radps: f64,
}

impl AbsoluteTolerances {
    /// Every kind's tolerance divided by `factor`.
    pub fn tightened(self, factor: f64) -> Self {
        AbsoluteTolerances {
            position_m: self.position_m / factor,
            velocity_mps: self.velocity_mps / factor,
            attitude: self.attitude / factor,
            rate_radps: self.rate_radps / factor,
        }
    }

    /// The same tolerance for every kind.
    pub fn uniform(atol: f64) -> Self {
        AbsoluteTolerances {
            position_m: atol,
            velocity_mps: atol,
            attitude: atol,
            rate_radps: atol,
        }
    }
}
