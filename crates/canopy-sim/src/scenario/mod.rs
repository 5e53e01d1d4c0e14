//! The validated description of one simulation: planet, atmosphere, parts, bodies, nodes,
//! lines, events, observers, integrator settings and limits.
//!
//! Everything is referred to by typed index (`BodyId`, `LineId`, …) so a scenario is cheap to
//! clone for a dispersed run and a reference can never dangle once `validate` has passed.

use crate::aero::AeroModel;
use crate::atmosphere::Atmosphere;
pub use crate::control::{
    ControllerSpec, EtpcParams, EtpcTable, SeparationChoice, TerminalDescentSpec,
};
pub use crate::geometry::Shape;
pub use crate::integrator::Method;
use crate::line::TensionLaw;
use crate::math::{Mat3, Quat, Vec3};
use crate::planet::Planet;
use thiserror::Error;

mod validate;

macro_rules! id_type {
    ($(#[$m:meta])* $name:ident) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(pub usize);
    };
}
id_type!(
    /// Index of a part in `Scenario::parts`.
    PartId
);
id_type!(
    /// Index of a body in `Scenario::bodies`.
    BodyId
);
id_type!(
    /// Index of a node in `Scenario::nodes`.
    NodeId
);
id_type!(
    /// Index of a line in `Scenario::lines`.
    LineId
);
id_type!(
    /// Index of an event in `Scenario::events`.
    EventId
);
id_type!(
    /// Index of an aerodynamic model in `Scenario::aero_models`.
    AeroId
);

/// A mass element, fixed in the structural frame of whichever body carries it.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// Name, unique among parts.
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in the structural frame, m.
    pub cm_m: Vec3,
    /// Inertia tensor about the part's own centre of mass, structural axes, kg m^2.
    pub inertia_kg_m2: Mat3,
    /// Inertia once deployed (a parachute's canopy and lines stretched out of their bag),
    /// taken from the `deploy_inertia` action on; None: the part keeps `inertia_kg_m2`.
    pub deployed_inertia_kg_m2: Option<Mat3>,
}

/// Degrees of freedom of a body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    /// Translation and rotation.
    Six,
    /// Translation only (point mass; attach-point offsets and moments are ignored).
    Three,
}

/// Kinematic state of a body's structural origin in the inertial frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// Position of the structural origin, m.
    pub position_m: Vec3,
    /// Velocity of the structural origin, m/s.
    pub velocity_mps: Vec3,
    /// Attitude, structural frame to inertial.
    pub attitude: Quat,
    /// Angular rate in structural axes, rad/s.
    pub rate_radps: Vec3,
}

/// A rigid body or point mass.
#[derive(Clone, Debug, PartialEq)]
pub struct BodySpec {
    /// Name, unique among bodies.
    pub name: String,
    /// Parts carried at the start (or, for a body created by `Detach`, the parts it takes).
    pub parts: Vec<PartId>,
    /// Degrees of freedom.
    pub dof: Dof,
    /// Aerodynamic model at the start.
    pub aero: Option<AeroId>,
    /// Radius of the bounding sphere about the centre of mass, m: the recontact shape when
    /// `shape` is none.
    pub bounding_radius_m: f64,
    /// Recontact shape (none: the bounding sphere).
    pub shape: Option<Shape>,
    /// Height of the centre of mass above the ground at contact, m.
    pub touchdown_height_m: f64,
    /// Initial state, for bodies flying at the start; `None` for bodies created by an event.
    pub initial: Option<BodyState>,
    /// Attitude controller, if any.
    pub controller: Option<ControllerSpec>,
    /// Terminal-descent engines, if any.
    pub propulsion: Option<TerminalDescentSpec>,
}

/// One end of a line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Endpoint {
    /// A point fixed on a part, in the structural frame of the body that carries it.
    Part {
        /// The part.
        part: PartId,
        /// Attach point, structural frame, m.
        point_m: Vec3,
    },
    /// A massless confluence point.
    Node(NodeId),
}

/// A massless confluence point (swivel). Its position is found from the force balance of its
/// lines; see `sim` for the method.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeSpec {
    /// Name, unique among nodes.
    pub name: String,
    /// Where the node starts: a point on a part (structural frame), m.
    pub initial_part: PartId,
    /// Initial position on that part, m.
    pub initial_point_m: Vec3,
}

/// A massless spring-damper line.
#[derive(Clone, Debug, PartialEq)]
pub struct LineSpec {
    /// Name, unique among lines.
    pub name: String,
    /// First end.
    pub a: Endpoint,
    /// Second end.
    pub b: Endpoint,
    /// Unstretched length, m.
    pub unstretched_length_m: f64,
    /// Tension law.
    pub law: TensionLaw,
    /// Whether the line is connected at the start.
    pub connected: bool,
}

/// A scalar watched by an event trigger.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Quantity {
    /// Simulation time, s.
    Time,
    /// Time since an event fired, s (armed only once it has).
    TimeSince(EventId),
    /// Mach number of a body.
    Mach(BodyId),
    /// Dynamic pressure on a body, Pa.
    DynamicPressure(BodyId),
    /// Height of a body's centre of mass above the ground, m.
    AltitudeAgl(BodyId),
    /// Height of a body's centre of mass above the reference surface, m.
    Altitude(BodyId),
    /// Air-relative speed of a body, m/s.
    Airspeed(BodyId),
    /// Distance of a body's centre of mass from the planet centre (flat planet: height), m.
    Radius(BodyId),
    /// Attach-point distance minus unstretched length of a line, m (crosses 0 at line stretch).
    LineExtension(LineId),
    /// Planet-relative speed the guidance's navigation reports for its body, m/s (the MSL
    /// parachute deploy trigger).
    NavigatedSpeed(BodyId),
    /// The range trigger (Mars 2020): the navigated along-track range to the guidance target,
    /// m, armed only inside the guidance's deploy speed window and forced at its low end (see
    /// `GuidanceSpec::range_trigger_window_mps`).
    RangeToGo(BodyId),
}

/// Which way the quantity must cross the threshold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// From above to at-or-below.
    Falling,
    /// From below to at-or-above.
    Rising,
}

/// When an event fires.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trigger {
    /// Watched quantity.
    pub quantity: Quantity,
    /// Crossing direction.
    pub direction: Direction,
    /// Threshold in the quantity's SI unit.
    pub threshold: f64,
}

/// An impulsive separation: equal and opposite impulses at one point on both bodies, sized so
/// that the two material points there move apart at `speed_mps` along `axis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    /// Point of action in the structural frame of the first body; `None` is the second body's
    /// centre of mass (a mortar firing its pack).
    pub point_m: Option<Vec3>,
    /// Direction the second body leaves along, structural frame of the first body (unit).
    pub axis: Vec3,
    /// Separation speed, m/s.
    pub speed_mps: f64,
}

/// What an event does, in the listed order.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Split `body`'s parts off `from` into a new free body (composite split, jettison, mortar
    /// ejection), optionally with a push.
    Detach {
        /// The body losing parts.
        from: BodyId,
        /// The body created from them (its `parts`).
        body: BodyId,
        /// Separation impulse, if any.
        push: Option<Push>,
    },
    /// Push two free bodies apart.
    Separate {
        /// First body (push point and axis in its frame).
        a: BodyId,
        /// Second body.
        b: BodyId,
        /// The push.
        push: Push,
    },
    /// Start a parachute's inflation clock (line stretch): its drag area grows from here.
    StartInflation(BodyId),
    /// Turn a 6DOF body so that its structural +x points along a line, from the line's end on
    /// the body toward its other end, keeping the centre of mass and its velocity; the body's
    /// rate becomes the line's rate of turn (its roll rate kept). At line stretch the packed
    /// canopy, whose attitude in the bag means nothing, becomes a canopy on its suspension
    /// lines: aligned with the line it hung on, so that its confluence point sits where the
    /// lines meet the riser.
    AlignToLine {
        /// The body turned.
        body: BodyId,
        /// The line it is turned along (one end on the body).
        line: LineId,
    },
    /// A part takes its deployed inertia (a packed canopy laid out along its lines at line
    /// stretch); the body carrying it keeps its angular momentum.
    DeployInertia(PartId),
    /// Connect a line.
    ConnectLine(LineId),
    /// Cut a line.
    CutLine(LineId),
    /// Change a body's aerodynamic model.
    SetAero(BodyId, Option<AeroId>),
    /// Switch a body's attitude controller on or off.
    SetController(BodyId, bool),
    /// Switch a body's terminal-descent engines on or off.
    SetPropulsion(BodyId, bool),
    /// Integrate on from here with another method or other tolerances, as POST's phases each
    /// set their own integration: an explicit method through the snatch and opening
    /// transients, an L-stable one for the long descent that the stiff lines would otherwise
    /// hold to the explicit method's stability limit.
    SetIntegrator {
        /// The method and its settings.
        method: Method,
        /// Its absolute tolerances by kind of state (none: its `atol` for all).
        atol_by_kind: Option<crate::integrator::AbsoluteTolerances>,
    },
    /// End the run.
    EndRun,
}

/// A named event.
#[derive(Clone, Debug, PartialEq)]
pub struct EventSpec {
    /// Name, unique among events.
    pub name: String,
    /// Firing condition.
    pub trigger: Trigger,
    /// A second condition that fires the event if it comes first (a backup: a deploy that must
    /// not come lower than an altitude, whatever the Mach number).
    pub backup: Option<Trigger>,
    /// Armed only after this event has fired (and at once if its condition already holds).
    pub armed_by: Option<EventId>,
    /// Actions, applied in order.
    pub actions: Vec<Action>,
}

/// Snatch and opening observer of a line.
#[derive(Clone, Debug, PartialEq)]
pub struct LineObserver {
    /// The line.
    pub line: LineId,
    /// The parachute whose line stretch opens the windows.
    pub chute: BodyId,
    /// Longest the snatch may last after line stretch, s: the snatch peak is the largest
    /// tension after line stretch until it falls back below half that peak (the rebound) or the
    /// window ends; the opening peak is the largest tension after it.
    pub snatch_window_s: f64,
}

/// Reference for touchdown downrange/crossrange.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TouchdownReference {
    /// Reference latitude, rad.
    pub latitude_rad: f64,
    /// Reference longitude, rad.
    pub longitude_rad: f64,
    /// Downrange direction, clockwise from north, rad.
    pub azimuth_rad: f64,
}

/// What the run measures as it goes.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ObserverSpec {
    /// Snatch/opening windows per line (every line gets its overall peak regardless).
    pub lines: Vec<LineObserver>,
    /// Parachutes whose deploy (detach) conditions are recorded.
    pub deploys: Vec<BodyId>,
    /// Body pairs whose closest approach is tracked even when `recontact.all_pairs` is off.
    pub pairs: Vec<(BodyId, BodyId)>,
    /// Which pairs recontact watches, and the arming rule.
    pub recontact: RecontactSpec,
    /// Reference point for touchdown ranges (default: the first body's start point, heading
    /// along its initial planet-relative velocity).
    pub touchdown_reference: Option<TouchdownReference>,
}

/// Recontact settings (see `sim::recontact` for the rule).
#[derive(Clone, Debug, PartialEq)]
pub struct RecontactSpec {
    /// Watch every body pair and every body-line pair (default).
    pub all_pairs: bool,
    /// Pairs not watched, by name (a body and a body or line).
    pub ignore: Vec<(String, String)>,
    /// Clearance at which a separating pair counts as clear, m.
    pub arming_distance_m: f64,
    /// Longest a separating pair may stay closer than the arming distance, s.
    pub arming_time_s: f64,
}

impl Default for RecontactSpec {
    fn default() -> Self {
        // assumption: 0.5 m clear, within 5 s: the MSL-family pushes (0.5-1 m/s, backshell and
        // heatshield) open half a metre in about a second; dispersible per scenario
        RecontactSpec {
            all_pairs: true,
            ignore: Vec::new(),
            arming_distance_m: 0.5,
            arming_time_s: 5.0,
        }
    }
}

/// Run limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// The run ends normally at this time, s.
    pub final_time_s: f64,
    /// The run fails after this many steps.
    pub max_steps: usize,
    /// Width of the bracket to which events are located, s.
    pub event_time_tolerance_s: f64,
    /// The run fails if it is still going at this simulated time, s (a descent that never
    /// lands); `final_time_s` earlier than this ends the run normally instead.
    pub max_time_s: Option<f64>,
    /// The run fails after this much wall-clock time, s. The one limit that depends on the
    /// machine: a run that hits it is not bit-reproducible (a replay fails again, elsewhere).
    pub max_wall_s: Option<f64>,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            final_time_s: 1e4,
            max_steps: 5_000_000,
            event_time_tolerance_s: 1e-9,
            max_time_s: None,
            max_wall_s: None,
        }
    }
}

/// Navigation errors of the guidance (all zero: the guidance sees the truth). Dead reckoning
/// from an uploaded state: the navigated position and velocity carry constant initial errors
/// and an accelerometer bias, integrated open loop from the start (inertial axes; the gravity
/// gradient's feedback on the error is neglected, about 8 % over 400 s at Mars).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct NavErrors {
    /// Initial position error, inertial axes, m.
    pub position_m: Vec3,
    /// Initial velocity error, inertial axes, m/s.
    pub velocity_mps: Vec3,
    /// Accelerometer bias, inertial axes, m/s^2.
    pub accel_bias_mps2: Vec3,
}

/// Entry guidance of one body (docs/entry-guidance-design.md): the Apollo-derived terminal
/// point controller commanding the bank of the body's attitude controller.
#[derive(Clone, Debug, PartialEq)]
pub struct GuidanceSpec {
    /// The guided body (it needs a controller).
    pub body: BodyId,
    /// The law's settings.
    pub params: EtpcParams,
    /// Reference table and target, built from the nominal scenario (none until built).
    pub table: Option<std::sync::Arc<EtpcTable>>,
    /// Closed loop (guidance commands the bank) or open loop (the controller's own bank
    /// schedule is flown; the navigation quantities still work).
    pub closed_loop: bool,
    /// The event whose firing ends the reference trajectory (the deploy trigger).
    pub reference_end: EventId,
    /// Navigation errors.
    pub navigation: NavErrors,
    /// Navigated-speed window (low, high) of the range trigger, m/s.
    pub range_trigger_window_mps: [f64; 2],
    /// The separation-altitude rule, if the guidance chooses where its body leaves the
    /// parachute.
    pub separation: Option<SeparationRule>,
}

/// The guidance's lander-separation rule (docs/entry-guidance-design.md §9): which event's
/// altitude threshold it sets, when that event is armed, and the band it chooses in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeparationRule {
    /// The event whose `altitude_agl_m` threshold the rule sets.
    pub event: EventId,
    /// Lowest and highest separation height above ground, m.
    pub altitude_agl_m: [f64; 2],
}

/// A complete simulation case.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// Planet.
    pub planet: Planet,
    /// Atmosphere.
    pub atmosphere: Atmosphere,
    /// Named aerodynamic models.
    pub aero_models: Vec<(String, AeroModel)>,
    /// Mass elements.
    pub parts: Vec<Part>,
    /// Bodies.
    pub bodies: Vec<BodySpec>,
    /// Massless confluence points.
    pub nodes: Vec<NodeSpec>,
    /// Lines.
    pub lines: Vec<LineSpec>,
    /// Events, in priority order for simultaneous firing.
    pub events: Vec<EventSpec>,
    /// Observers.
    pub observers: ObserverSpec,
    /// Integration method.
    pub method: Method,
    /// Absolute tolerances by kind of state for the adaptive method (none: its `atol` for all).
    pub atol_by_kind: Option<crate::integrator::AbsoluteTolerances>,
    /// Limits.
    pub limits: Limits,
    /// Start time, s.
    pub start_time_s: f64,
    /// Entry guidance, if any.
    pub guidance: Option<GuidanceSpec>,
}

/// Why a scenario was refused; `path` names the offending field.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{path}: {message}")]
pub struct ScenarioError {
    /// Field path, e.g. `lines.riser.stiffness_n_per_m`.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

impl Scenario {
    /// An empty scenario on the given planet and atmosphere.
    pub fn new(name: &str, planet: Planet, atmosphere: Atmosphere) -> Self {
        Scenario {
            name: name.to_string(),
            planet,
            atmosphere,
            aero_models: Vec::new(),
            parts: Vec::new(),
            bodies: Vec::new(),
            nodes: Vec::new(),
            lines: Vec::new(),
            events: Vec::new(),
            observers: ObserverSpec::default(),
            method: Method::default(),
            atol_by_kind: None,
            limits: Limits::default(),
            start_time_s: 0.0,
            guidance: None,
        }
    }

    /// Adds a part.
    pub fn add_part(&mut self, part: Part) -> PartId {
        self.parts.push(part);
        PartId(self.parts.len() - 1)
    }

    /// Adds a body.
    pub fn add_body(&mut self, body: BodySpec) -> BodyId {
        self.bodies.push(body);
        BodyId(self.bodies.len() - 1)
    }

    /// Adds an aerodynamic model.
    pub fn add_aero(&mut self, name: &str, model: AeroModel) -> AeroId {
        self.aero_models.push((name.to_string(), model));
        AeroId(self.aero_models.len() - 1)
    }

    /// Adds a node.
    pub fn add_node(&mut self, node: NodeSpec) -> NodeId {
        self.nodes.push(node);
        NodeId(self.nodes.len() - 1)
    }

    /// Adds a line.
    pub fn add_line(&mut self, line: LineSpec) -> LineId {
        self.lines.push(line);
        LineId(self.lines.len() - 1)
    }

    /// Adds an event.
    pub fn add_event(&mut self, event: EventSpec) -> EventId {
        self.events.push(event);
        EventId(self.events.len() - 1)
    }

    /// Looks a body up by name.
    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name).map(BodyId)
    }

    /// Looks a line up by name.
    pub fn line_id(&self, name: &str) -> Option<LineId> {
        self.lines.iter().position(|l| l.name == name).map(LineId)
    }

    /// The scenario with its integrator, and every integrator an event switches to, `factor`
    /// times tighter: rtol and every atol divided by it, a fixed RK4 step by its fourth root
    /// (a convergence check: the accuracy example, the tests against a tight run).
    pub fn tightened(mut self, factor: f64) -> Self {
        self.method = self.method.tightened(factor);
        self.atol_by_kind = self.atol_by_kind.map(|k| k.tightened(factor));
        for event in &mut self.events {
            for action in &mut event.actions {
                if let Action::SetIntegrator {
                    method,
                    atol_by_kind,
                } = action
                {
                    *method = method.tightened(factor);
                    *atol_by_kind = atol_by_kind.map(|k| k.tightened(factor));
                }
            }
        }
        self
    }

    /// Looks an event up by name.
    pub fn event_id(&self, name: &str) -> Option<EventId> {
        self.events.iter().position(|e| e.name == name).map(EventId)
    }
}
