//! The ranges a scenario's values must lie in to be represented faithfully
//! by both solvers, with the reason for each. They are wide (a car occupant
//! sits far inside every one); what lies outside them is either not a body,
//! a spring or a crash, or a value one of the solvers would silently
//! misrepresent (Rapier treats an inverse mass or inertia below 1e-20 as
//! zero, and caps speeds), so it is refused with the key named rather than
//! run into a wrong answer. `docs/reference/scenario-keys.md` lists them.
//!
//! Limits that depend on the step (stability, Rapier's soft-spring cut-off,
//! the work a run may ask for) need the model and are checked before a run
//! by [`crate::solver::limits`].

use super::reader::Range;

/// Masses of the three bodies \[kg\]: Rapier inverts masses and treats an
/// inverse below 1e-20 as an infinitely heavy body; 1e18 keeps a factor 100.
pub(crate) const MASS_KG: Range = Range {
    lo: 1e-3,
    open_lo: false,
    hi: 1e18,
    why: "the engine treats a body heavier than about 1e20 kg as immovable, and a body part is heavier than a gram",
};

/// Lengths of bodies 2 and 3 \[m\]: their rod inertias m·l²/12 must stay
/// representable; a millimetre to a hundred metres covers any occupant.
pub(crate) const LENGTH_M: Range = Range {
    lo: 1e-3,
    open_lo: false,
    hi: 100.0,
    why: "a segment's rod inertia m·l²/12 must stay representable; a millimetre to 100 m covers any occupant",
};

/// Spring stiffnesses \[N/m, N·m/rad\]: the lower end is a step-dependent
/// limit of the engine (see `solver::limits`); above 1e15 the potential
/// energy of a centimetre's deflection (1e11 J) swamps every other term of
/// the energy balance in f64.
pub(crate) const STIFFNESS: Range = Range {
    lo: 0.0,
    open_lo: true,
    hi: 1e15,
    why: "a stiffer spring's energy swamps the energy balance the run is judged by",
};

/// Body 1's initial speed \[m/s\]: 100 m/s (360 km/h) is beyond any crash
/// test; the engine's own speed cap is lifted, so nothing is clipped below it.
pub(crate) const SPEED_M_PER_S: Range = Range {
    lo: -100.0,
    open_lo: false,
    hi: 100.0,
    why: "100 m/s (360 km/h) is beyond any crash test",
};

/// Initial rotation rates \[rad/s\]: Rapier limits a body's rotation per
/// substep; 1000 rad/s keeps it below a degree per default substep.
pub(crate) const RATE_RAD_PER_S: Range = Range {
    lo: -1e3,
    open_lo: false,
    hi: 1e3,
    why: "the engine limits a body's rotation per substep; 1000 rad/s is far beyond any occupant",
};

/// Initial angles and body 1's initial displacement: any finite value is a
/// pose, but beyond these the sines lose their digits.
pub(crate) const ANGLE_RAD: Range = Range {
    lo: -1e3,
    open_lo: false,
    hi: 1e3,
    why: "beyond a thousand radians the angle's sine loses its digits",
};
pub(crate) const X1_M: Range = Range {
    lo: -100.0,
    open_lo: false,
    hi: 100.0,
    why: "body 1's displacement is the front structure's crush, metres at most",
};

/// Gravity \[m/s²\].
pub(crate) const GRAVITY_M_PER_S2: Range = Range {
    lo: 0.0,
    open_lo: false,
    hi: 1e3,
    why: "a hundred times the Earth's gravity is beyond any test",
};

/// The end of the run \[s\]: a microsecond to three hours; the work a run
/// asks for is bounded separately by its steps.
pub(crate) const T_END_S: Range = Range {
    lo: 1e-6,
    open_lo: false,
    hi: 1e4,
    why: "a run spans a microsecond to a few hours (a crash lasts about 0.1 s)",
};

/// Solver steps and the output interval \[s\]: below a nanosecond, t + dt
/// loses the step's digits over a crash's duration.
pub(crate) const STEP_S: Range = Range {
    lo: 1e-9,
    open_lo: false,
    hi: 1e4,
    why: "below a nanosecond a step loses its own digits when added to the time",
};

/// The analytic solver's DOP853 relative tolerance: below 1e-14 the local
/// error it asks for is under f64's round-off (the steps would shrink
/// without end); above 1e-2 the result is no longer a solution to judge.
pub(crate) const RTOL: Range = Range {
    lo: 1e-14,
    open_lo: false,
    hi: 1e-2,
    why: "below 1e-14 the error asked for is under f64's round-off, and above 1e-2 the result is not worth judging",
};
/// DOP853's absolute tolerance, in each state's own unit (m, rad, m/s,
/// rad/s, J): a floor for components passing through zero.
pub(crate) const ATOL: Range = Range {
    lo: 1e-16,
    open_lo: false,
    hi: 1.0,
    why: "an error floor below 1e-16 is under round-off, and above 1 (metre, radian) it is no floor",
};

/// The head's radius \[m\] and panel coordinates \[m\].
pub(crate) const HEAD_RADIUS_M: Range = Range {
    lo: 1e-3,
    open_lo: false,
    hi: 10.0,
    why: "a head is between a millimetre and 10 m across",
};
/// Panel coordinates stay within this distance of the hip \[m\]: far
/// beyond any car, and small enough that the polygon tests cannot overflow.
pub(crate) const PANEL_COORDINATE_M: f64 = 100.0;
/// The most vertices a panel may have.
pub(crate) const MAX_PANEL_POINTS: usize = 1000;
/// The most panels a scenario may have.
pub(crate) const MAX_PANELS: usize = 100;
/// The longest scenario or panel name: names become folder names.
pub(crate) const MAX_NAME_CHARS: usize = 64;
/// The largest scenario file read \[bytes\]: a scenario is a page of TOML;
/// this keeps `run /dev/zero` from growing without bound.
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// `[contact]` values.
pub(crate) const CONTACT_STIFFNESS: Range = Range {
    lo: 0.0,
    open_lo: true,
    hi: 1e15,
    why: "a stiffer panel's energy swamps the energy balance the run is judged by",
};
pub(crate) const CONTACT_EXPONENT: Range = Range {
    lo: 1.0,
    open_lo: false,
    hi: 10.0,
    why: "a force that grows no slower than the penetration, and no faster than its 10th power",
};
pub(crate) const CONTACT_DAMPING: Range = Range {
    lo: 0.0,
    open_lo: false,
    hi: 1e12,
    why: "beyond 1e12 N·s/m the damper is a rigid wall that no step resolves",
};
pub(crate) const FRICTION: Range = Range {
    lo: 0.0,
    open_lo: false,
    hi: 10.0,
    why: "a friction coefficient beyond 10 is no surface pair",
};

/// `[pulse]` peaks \[g, m/s²\] and durations \[s\].
pub(crate) const PULSE_PEAK_G: Range = Range {
    lo: 0.0,
    open_lo: true,
    hi: 1000.0,
    why: "a crash pulse peaks at tens of g, never a thousand",
};
pub(crate) const PULSE_PEAK_M_PER_S2: Range = Range {
    lo: 0.0,
    open_lo: true,
    hi: 1e4,
    why: "a crash pulse peaks at hundreds of m/s², never 1e4",
};
pub(crate) const PULSE_DURATION_S: Range = Range {
    lo: 0.0,
    open_lo: true,
    hi: 10.0,
    why: "a crash pulse lasts tens of milliseconds",
};
/// The most rows of a `table` pulse a run keeps (those up to
/// `simulation.t_end_s`, and the first past it): every row is a corner of
/// a1 the solvers step onto, and each costs some hundred bytes in the
/// model, so a table finer than this is refused rather than held. 10 s at
/// 10 kHz, 1 s at 100 kHz: ample for a crash pulse, which CFC 60 limits to
/// 100 Hz.
pub const MAX_PULSE_TABLE_ROWS: usize = 100_000;
pub(crate) const PULSE_PART_S: Range = Range {
    lo: 0.0,
    open_lo: false,
    hi: 10.0,
    why: "a crash pulse lasts tens of milliseconds",
};
