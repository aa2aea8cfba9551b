//! The analytic solver: the paper's equations of motion integrated by the
//! fixed-step RK4 of [`ode`](super::ode) or the adaptive DOP853 of
//! [`dop853`](super::dop853), through their one [`Integrator`] seam: the
//! physics below is written once for both.
//!
//! **Steps.** RK4 lands its steps on every output time; DOP853 steps past
//! them and gives the state there by its dense output, so output times
//! never change its trajectory. Both end a step on every kink of a crash
//! pulse, so no step straddles one.
//!
//! **Contact.** With panels, the head's gap is watched at every step (and,
//! for DOP853, at every output time and along its dense output at most
//! [`EVENT_SCAN_S`] apart, so no dip RK4's steps would see is missed), and
//! its first zero crossing refined along the integrator's own trajectory
//! (see [`Rk4::advance_watching`]) to 1e-12 s. With a `[contact]` law the
//! impact is resolved by locating every switch of the law as an event and
//! restarting the steps there: onset (gap = 0), the turn from loading to
//! unloading (δ̇ = 0), reloading, and release (δ = 0). Between switches the
//! force is smooth, so RK4 keeps its fourth order through the impact
//! (measured in `tests/impact_validation.rs`), and DOP853 starts a fresh
//! step (no stage carried over) at each switch. Every panel the head
//! penetrates pushes, with its own mode and events; the event function is
//! the least of theirs, and every panel whose own event crossed at the
//! located time takes its next piece. While the law acts RK4 splits a step
//! longer than the contact's stability limit (stiffness, damping and
//! friction's slip damping) into substeps ([`OdeSystem::step_limit`]).

use super::dop853::{Dop853, Dop853Settings};
use super::ode::{AtEvent, Integrator, OdeFailure, OdeSystem, Rk4};
use super::{SolveError, Solver, SolverKind, StepAdvice};
use crate::history::Sample;
use crate::model::contact::law::{
    Branch, ContactLaw, FRICTION_SLIP_M_PER_S, panel_penetration, panel_penetration_with,
    response_touching_with,
};
use crate::model::contact::{ContactEvent, ContactGeometry, Feature};
use crate::model::{Accelerations, Dynamics, Model, State, Trig};

/// DOP853 watches the contact's event function along its dense output at
/// least this often \[s\]: RK4's default step, so the adaptive steps miss no
/// dip into a panel that RK4 would see.
pub const EVENT_SCAN_S: f64 = crate::scenario::DEFAULT_ANALYTIC_DT_S;
/// DOP853's shortest step \[s\]; needing one below it means the tolerances
/// cannot be met. Far below any time scale of the model, because the steps
/// must pass a jump of the contact force that is no event: where the head
/// overlaps a panel's corner, the deepest-penetration normal can switch from
/// one face to the other at once, and DOP853 steps over it at about 1e-13 s
/// (a `paper_impact` sweep case: head 6 kg, 15 m/s, panel 5 cm closer).
/// At t ≈ 0.1 s, 1e-15 s is still some 70 units of f64's last place.
pub const MIN_STEP_S: f64 = 1e-15;
/// DOP853's most steps per run, kept and rejected (a few seconds on one
/// core; the paper's run takes about 30).
pub const MAX_DOP853_STEPS: u64 = 10_000_000;

/// Time scale that turns δ̇ into a length, so "δ reaches 0" and "δ̇
/// reaches 0" can share one event function \[s\].
const RATE_SCALE_S: f64 = 1e-3;

pub use crate::model::contact::law::Mode;

/// One panel's piece of the motion: the law's mode on it and, while
/// touching, its feature nearest the head's centre. A change of either is
/// an event; each panel has its own.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece {
    mode: Mode,
    feature: Option<Feature>,
}

impl Piece {
    const FREE: Piece = Piece {
        mode: Mode::Free,
        feature: None,
    };
}

/// RK4's step on the contact is limited to half its stability bound on
/// the real axis (2.785) and the imaginary axis (2√2), as ω·h and c·h/m.
const RK4_CONTACT_MAX_LAMBDA_DT: f64 = super::limits::RK4_MAX_OMEGA_DT;

/// The model's equations as a first-order system in y = (q, q̇), with the
/// contact force of every panel's current mode.
struct Equations<'m> {
    dynamics: Dynamics,
    model: &'m Model,
    contact: Option<(&'m ContactGeometry, &'m ContactLaw)>,
    /// Per panel (under a law).
    modes: Vec<Mode>,
    /// Any panel touching.
    touching: bool,
    /// Body 1's motion is prescribed.
    pulse: bool,
    /// Any damper is on: the dissipation D is integrated.
    damped: bool,
    /// The head's least effective mass on a panel, under a law \[kg\].
    contact_mass_kg: Option<f64>,
    /// The last kink of the pulse passed (0 before the first): a1 is taken
    /// on the stretch that begins there, so a step from a jump of a1 sees
    /// the side it steps into.
    segment_start: f64,
}

impl Equations<'_> {
    fn accelerations(&self, t: f64, s: &State, trig: &Trig) -> Accelerations {
        let mut q: Option<[f64; 3]> = None;
        if let (true, Some((geometry, law))) = (self.touching, self.contact) {
            let k = self.model.head_kinematics(s, trig);
            for (i, mode) in self.modes.iter().enumerate() {
                let Mode::Touching(branch) = *mode else {
                    continue;
                };
                // by the mode, whatever the sign of δ just after the onset
                let p = panel_penetration_with(geometry, i, &k);
                let g =
                    response_touching_with(self.model, geometry, law, s, branch, p, &k).generalized;
                q = Some(match q {
                    None => g,
                    Some(q) => [q[0] + g[0], q[1] + g[1], q[2] + g[2]],
                });
            }
        }
        self.dynamics.accelerations_in_segment_with(
            t,
            self.segment_start,
            s,
            q.unwrap_or([0.0; 3]),
            trig,
        )
    }

    /// y' at (t, y), and the sines and cosines of its angles it was
    /// computed from (which a sample there takes over).
    #[inline]
    fn derivative_and_trig(&self, t: f64, y: &[f64; N]) -> ([f64; N], Trig) {
        let s = state_of(y);
        let trig = Trig::of(&s);
        let a = self.accelerations(t, &s, &trig);
        let work_rate = if self.pulse {
            self.dynamics.prescribed_force_with(&s, &a, &trig) * s.v1_m_per_s
        } else {
            0.0
        };
        let damping_power = if self.damped {
            self.model.damping_power_w(&s)
        } else {
            0.0
        };
        (
            [
                y[3],
                y[4],
                y[5],
                a.a1_m_per_s2,
                a.eps2_rad_per_s2,
                a.eps3_rad_per_s2,
                work_rate,
                damping_power,
            ],
            trig,
        )
    }

    /// RK4's longest stable step on the contact at a state: the touching
    /// panels' stiffness (local, e·k·δ^(e−1)), damping and friction's slip
    /// damping μ·F_n/v_reg, added, on the head's least effective mass, kept
    /// to [`RK4_CONTACT_MAX_LAMBDA_DT`] over the largest rate
    /// max(ω, c/m). Infinite while nothing touches.
    fn contact_step_limit(&self, s: &State) -> f64 {
        let (true, Some((geometry, law)), Some(m)) =
            (self.touching, self.contact, self.contact_mass_kg)
        else {
            return f64::INFINITY;
        };
        let (mut k, mut c) = (0.0, 0.0);
        for (i, mode) in self.modes.iter().enumerate() {
            let Mode::Touching(branch) = *mode else {
                continue;
            };
            let p = panel_penetration(self.model, geometry, i, s);
            k += super::limits::ContactSpring::of(law, m, p.1).stiffness_n_per_m;
            if branch == Branch::Loading {
                c += law.damping_n_s_per_m;
            }
            let f_n = law.touching_force_n(p.1, p.2, branch);
            c += law.friction * f_n / FRICTION_SLIP_M_PER_S;
        }
        let rate = (k / m).sqrt().max(c / m);
        if rate > 0.0 {
            RK4_CONTACT_MAX_LAMBDA_DT / rate
        } else {
            f64::INFINITY
        }
    }
}

/// The integrated state: (q, q̇); under a pulse, the work W the
/// prescribed motion has done on the occupant (Ẇ = λ·v1; 0 otherwise);
/// and the energy D the dampers have dissipated (Ḋ = c01·v1² + c12·ω2² +
/// c23·(ω3 − ω2)² ≥ 0; 0 undamped), integrated at the integrator's order
/// alongside the motion.
const N: usize = 8;

fn state_of(y: &[f64; N]) -> State {
    State::from_array(&[y[0], y[1], y[2], y[3], y[4], y[5]])
}

impl OdeSystem<N> for Equations<'_> {
    /// DOP853 controls its error on (q, q̇) and the pulse's work, as before
    /// the dampers came: D (the last state) is a quadrature of the motion,
    /// integrated at the method's order, and an undamped run takes the
    /// same steps to the last bit.
    fn error_controlled(&self) -> usize {
        N - 1
    }

    fn step_limit(&self, _t: f64, y: &[f64; N]) -> f64 {
        if self.touching {
            self.contact_step_limit(&state_of(y))
        } else {
            f64::INFINITY
        }
    }

    #[inline]
    fn derivative(&self, t: f64, y: &[f64; N]) -> [f64; N] {
        self.derivative_and_trig(t, y).0
    }
}

/// The equations, keeping the sines and cosines of the last evaluation:
/// what a sample asks the integrator's derivative through, so that where
/// the integrator evaluates it afresh the sample takes them over, and
/// where the integrator already has it (RK4's next first stage, DOP853's
/// last stage at a step's end) nothing is evaluated at all.
struct Keeping<'e, 'm> {
    equations: &'e Equations<'m>,
    trig: std::cell::Cell<Option<Trig>>,
}

impl OdeSystem<N> for Keeping<'_, '_> {
    fn error_controlled(&self) -> usize {
        self.equations.error_controlled()
    }

    fn step_limit(&self, t: f64, y: &[f64; N]) -> f64 {
        self.equations.step_limit(t, y)
    }

    fn derivative(&self, t: f64, y: &[f64; N]) -> [f64; N] {
        let (d, trig) = self.equations.derivative_and_trig(t, y);
        self.trig.set(Some(trig));
        d
    }
}

/// RK4 or DOP853 on A(q)·q̈ = F(q, q̇) + Q_contact; accelerations in the
/// samples come from the equations of motion at the sampled state.
pub struct AnalyticSolver<'m, I: Integrator<N> = Rk4<N>> {
    model: &'m Model,
    equations: Equations<'m>,
    /// RK4's step, for messages.
    dt_s: f64,
    /// DOP853's (rtol, atol), for messages.
    tolerances: (f64, f64),
    integrator: I,
    /// The pulse's kinks still ahead: the steps land on them.
    kinks: Vec<f64>,
    stop_at_contact: bool,
    contact: Option<ContactEvent>,
    /// (onset, release) of every contact under the law, with any panel;
    /// release `None` while touching.
    intervals: Vec<(f64, Option<f64>)>,
    /// The same per panel.
    panel_intervals: Vec<Vec<(f64, Option<f64>)>>,
    stopped: bool,
    /// The event function's value where the last watched advance ended
    /// (time, generation of the pieces, value): the next advance starts
    /// there, and the gap query (a GJK distance) is not repeated for it.
    event_memo: std::cell::Cell<Option<(f64, u64, f64)>>,
    /// Under a law, per panel: its piece of the motion.
    pieces: Vec<Piece>,
    /// Counts the changes of `pieces`.
    generation: u64,
    /// While every panel is free: where the clearance was last computed,
    /// (θ2, θ3, clearance), so the event function can often answer by a
    /// bound instead (see [`AnalyticSolver::free_event_value`]).
    clearance_ref: ClearanceRef,
    /// Whether the event function may answer by that bound (always, but
    /// for the tests that compare with it off).
    gap_skip: bool,
}

/// (θ2, θ3, clearance) where the clearance was last computed.
type ClearanceRef = std::cell::Cell<Option<(f64, f64, f64)>>;

/// The event function answers by its bound only where the bound exceeds
/// this many times the head centre's travel over one spacing of the event
/// function's evaluations at its current speed (plus [`SKIP_FLOOR_M`]).
/// No onset can be missed whatever the margin (the bound is a rigorous
/// lower bound of the gap, positive wherever it answers); the margin keeps
/// the event function's value at the start of the step in which a contact
/// begins the clearance itself (the head would have to travel four times
/// its speed's worth in one step otherwise), so the refinement starts from
/// the same bracket and finds the contact time to the same bit as without
/// the bound (in every repository scenario and in the tests).
const SKIP_SPEED_MARGIN: f64 = 4.0;
/// See [`SKIP_SPEED_MARGIN`] \[m\].
const SKIP_FLOOR_M: f64 = 1e-3;

/// The initial state, work and dissipation integrals 0.
fn initial(model: &Model) -> [f64; N] {
    let y = model.initial.to_array();
    [y[0], y[1], y[2], y[3], y[4], y[5], 0.0, 0.0]
}

/// What an error of the analytic solver of `settings` tells the user to
/// change: RK4's step or DOP853's tolerances.
pub fn step_advice(settings: &crate::scenario::AnalyticSettings) -> StepAdvice {
    match settings.method() {
        crate::scenario::AnalyticMethod::Rk4 => {
            StepAdvice::fixed(SolverKind::Analytic, settings.dt_s)
        }
        crate::scenario::AnalyticMethod::Dop853 => StepAdvice::Tolerances {
            rtol: settings.rtol,
            atol: settings.atol,
        },
    }
}

/// The analytic solver of `settings`' method (which the command has
/// resolved: an unset method runs RK4).
pub fn solver<'m>(
    model: &'m Model,
    settings: &crate::scenario::AnalyticSettings,
    stop_at_contact: bool,
) -> Box<dyn Solver + 'm> {
    match settings.method() {
        crate::scenario::AnalyticMethod::Rk4 => {
            Box::new(AnalyticSolver::new(model, settings.dt_s).stop_at_contact(stop_at_contact))
        }
        crate::scenario::AnalyticMethod::Dop853 => Box::new(
            AnalyticSolver::dop853(model, settings.rtol, settings.atol)
                .stop_at_contact(stop_at_contact),
        ),
    }
}

impl<'m> AnalyticSolver<'m, Rk4<N>> {
    /// RK4 at the fixed step `dt_s`.
    pub fn new(model: &'m Model, dt_s: f64) -> Self {
        Self::with(model, Rk4::new(0.0, initial(model), dt_s), dt_s, (0.0, 0.0))
    }
}

impl<'m> AnalyticSolver<'m, Dop853<N>> {
    /// DOP853 at the tolerances `rtol`, `atol` (each state in its own unit).
    pub fn dop853(model: &'m Model, rtol: f64, atol: f64) -> Self {
        let settings = Dop853Settings {
            rtol,
            atol,
            max_step: f64::INFINITY,
            min_step: MIN_STEP_S,
            max_steps: MAX_DOP853_STEPS,
            event_scan: EVENT_SCAN_S,
        };
        Self::with(
            model,
            Dop853::new(0.0, initial(model), settings),
            0.0,
            (rtol, atol),
        )
    }

    /// Steps taken so far: (kept, rejected).
    pub fn step_counts(&self) -> (u64, u64) {
        self.integrator.step_counts()
    }
}

impl<'m, I: Integrator<N>> AnalyticSolver<'m, I> {
    fn with(model: &'m Model, integrator: I, dt_s: f64, tolerances: (f64, f64)) -> Self {
        let contact = model.contact.as_ref().zip(model.contact_law.as_ref());
        let panels = contact.map_or(0, |(g, _)| g.panels.len());
        AnalyticSolver {
            model,
            equations: Equations {
                dynamics: model.dynamics(),
                model,
                contact,
                modes: vec![Mode::Free; panels],
                touching: false,
                pulse: model.base.pulse().is_some(),
                damped: model.is_damped(),
                contact_mass_kg: super::limits::least_contact_mass_kg(model),
                segment_start: 0.0,
            },
            dt_s,
            tolerances,
            integrator,
            kinks: model
                .base
                .pulse()
                .map(|p| p.kinks().into_iter().rev().collect())
                .unwrap_or_default(),
            stop_at_contact: false,
            contact: None,
            intervals: Vec::new(),
            panel_intervals: vec![Vec::new(); panels],
            stopped: false,
            event_memo: std::cell::Cell::new(None),
            pieces: vec![Piece::FREE; panels],
            generation: 0,
            clearance_ref: std::cell::Cell::new(None),
            gap_skip: true,
        }
    }

    /// End the run at the first contact instead of running on through it.
    pub fn stop_at_contact(mut self, stop: bool) -> Self {
        self.stop_at_contact = stop;
        self
    }

    /// Without the event function's bound (for the tests comparing with it).
    #[cfg(test)]
    fn without_gap_skip(mut self) -> Self {
        self.gap_skip = false;
        self
    }

    /// The event function while every panel is free (or without a law):
    /// the clearance, or, while it cannot be near zero, a lower bound of it
    /// that costs no sine. The head centre, l2·(sin θ2, cos θ2) + d·(sin θ3,
    /// cos θ3), moves at most l2·|Δθ2| + |d|·|Δθ3| (a chord is no longer
    /// than its arc), and the gap moves no more than the centre (a signed
    /// distance is 1-Lipschitz); so the clearance computed at a reference
    /// configuration, less that travel, is a lower bound of the gap. Where
    /// it is above the margin ([`SKIP_SPEED_MARGIN`]) it is the answer: its
    /// sign is the gap's, which is all the event needs; elsewhere the
    /// clearance is computed and becomes the reference. `spacing_s`: the
    /// longest time between two evaluations; `reference`: `None` where the
    /// bound may not answer (a panel touching, or the skip off).
    fn free_event_value(
        model: &Model,
        reference: Option<&ClearanceRef>,
        y: &[f64; N],
        spacing_s: f64,
        exact: impl FnOnce() -> f64,
    ) -> f64 {
        let Some(reference) = reference else {
            return exact();
        };
        let l2 = model.torso.length_m;
        let d = model.head_center_from_neck_m().abs();
        if let Some((th2, th3, g)) = reference.get() {
            let lower = g - (l2 * (y[1] - th2).abs() + d * (y[2] - th3).abs());
            let speed = l2 * y[4].abs() + d * y[5].abs();
            if lower > SKIP_SPEED_MARGIN * speed * spacing_s + SKIP_FLOOR_M {
                return lower;
            }
        }
        let g = exact();
        reference.set(Some((y[1], y[2], g)));
        g
    }

    /// The state at the integrator's current time.
    pub fn state(&self) -> State {
        state_of(self.integrator.y())
    }

    /// The contact law's mode on the panel nearest its first contact (the
    /// first panel touching, else free).
    pub fn mode(&self) -> Mode {
        self.equations
            .modes
            .iter()
            .copied()
            .find(|m| *m != Mode::Free)
            .unwrap_or(Mode::Free)
    }

    /// The contact law's mode on every panel, in panel order.
    pub fn modes(&self) -> &[Mode] {
        &self.equations.modes
    }

    /// Steps RK4 split to keep the contact's force stable (see
    /// [`OdeSystem::step_limit`]); 0 for DOP853, which chooses its own.
    pub fn contact_substeps(&self) -> u64 {
        self.integrator.limited_substeps()
    }

    /// The event function of panel `i` in its piece: its crossing into ≤ 0
    /// ends the piece.
    fn panel_event_value(
        model: &Model,
        geometry: &ContactGeometry,
        i: usize,
        piece: Piece,
        s: &State,
    ) -> f64 {
        let law = match piece.mode {
            Mode::Free => return geometry.panel_clearance_m(i, model.head_center_rel_m(s)),
            Mode::Touching(Branch::Loading) => {
                panel_penetration(model, geometry, i, s).2 * RATE_SCALE_S
            }
            Mode::Touching(Branch::Unloading) => {
                // the signed depth −gap, not the clamped δ: past the release
                // it turns negative, so the root is a real crossing
                let (gap, _, rate) = panel_penetration(model, geometry, i, s);
                (-gap.distance_m).min(-rate * RATE_SCALE_S)
            }
        };
        law.min(Self::feature_margin(model, geometry, i, piece.feature, s).0)
    }

    /// The event function of every panel's piece: the least of theirs
    /// (without a law, the clearance to the nearest panel).
    fn event_value(
        model: &Model,
        geometry: &ContactGeometry,
        pieces: &[Piece],
        y: &[f64; N],
    ) -> f64 {
        let s = state_of(y);
        if pieces.is_empty() {
            return geometry.clearance_m(model.head_center_rel_m(&s));
        }
        pieces
            .iter()
            .enumerate()
            .map(|(i, p)| Self::panel_event_value(model, geometry, i, *p, &s))
            .fold(f64::INFINITY, f64::min)
    }

    /// How far the head's centre is inside the region of panel `i`'s
    /// feature, and the feature beyond (∞ with no feature).
    fn feature_margin(
        model: &Model,
        geometry: &ContactGeometry,
        i: usize,
        feature: Option<Feature>,
        s: &State,
    ) -> (f64, Option<Feature>) {
        feature.map_or((f64::INFINITY, None), |f| {
            let (margin, beyond) = geometry.panels[i].feature_margin(f, model.head_center_rel_m(s));
            (margin, Some(beyond))
        })
    }

    /// What follows an event of panel `i`'s piece at state `s`: the law's
    /// next mode, or the panel's next feature.
    fn next_piece(&self, geometry: &ContactGeometry, i: usize, s: &State) -> Piece {
        let Piece { mode, feature } = self.pieces[i];
        let (margin, beyond) = Self::feature_margin(self.model, geometry, i, feature, s);
        let free = Piece {
            mode,
            feature: None,
        };
        let law = Self::panel_event_value(self.model, geometry, i, free, s);
        if margin < law {
            // the head passed to the next feature
            return Piece {
                mode,
                feature: beyond,
            };
        }
        // from unloading: released when δ reached 0 before δ̇ turned
        let released = mode == Mode::Touching(Branch::Unloading) && {
            let (gap, _, rate) = panel_penetration(self.model, geometry, i, s);
            -gap.distance_m <= -rate * RATE_SCALE_S
        };
        let next = mode.after_event(released);
        let feature = match (mode, next) {
            (_, Mode::Free) => None,
            (Mode::Free, _) => Some(geometry.panels[i].feature(self.model.head_center_rel_m(s))),
            _ => feature,
        };
        Piece {
            mode: next,
            feature,
        }
    }

    fn failed(&self) -> impl Fn(OdeFailure) -> SolveError + '_ {
        |failure| {
            let (rtol, atol) = self.tolerances;
            match failure {
                OdeFailure::NonFinite { t } => SolveError::NonFinite {
                    solver: SolverKind::Analytic,
                    t_s: t,
                    step: if self.tolerances == (0.0, 0.0) {
                        StepAdvice::fixed(SolverKind::Analytic, self.dt_s)
                    } else {
                        StepAdvice::Tolerances { rtol, atol }
                    },
                },
                OdeFailure::StepTooSmall { t, h } => SolveError::Tolerances {
                    t_s: t,
                    cause: format!(
                        "it needed a step of {h:.3e} s, below its smallest ({MIN_STEP_S:e} s)"
                    ),
                    rtol,
                    atol,
                },
                OdeFailure::StepLimit { t, limit } => SolveError::ContactTooStiff {
                    solver: SolverKind::Analytic,
                    t_s: t,
                    substep_s: limit,
                    most: super::ode::MAX_SUBSTEPS,
                    dt_s: self.dt_s,
                },
                OdeFailure::TooManySteps { t, steps } => SolveError::Tolerances {
                    t_s: t,
                    cause: format!("it had taken {steps} steps, the most a run may take"),
                    rtol,
                    atol,
                },
            }
        }
    }

    /// Advances to `t_s`, landing on every kink of the pulse on the way
    /// (so no step straddles one and RK4 keeps its order); `false` when the
    /// run stopped at the first contact.
    fn integrate_to(&mut self, t_s: f64) -> Result<bool, SolveError> {
        while let Some(&kink) = self.kinks.last() {
            if kink > t_s {
                break;
            }
            self.kinks.pop();
            if kink > self.integrator.t() && !self.integrate_smoothly_to(kink, kink)? {
                return Ok(false);
            }
            // past the kink: a jump of a1 there is two pieces, and the
            // steps from it take the new one (its derivative afresh)
            self.equations.segment_start = kink;
            self.integrator.forget_derivative();
        }
        let horizon = self.kinks.last().copied().unwrap_or(f64::INFINITY);
        self.integrate_smoothly_to(t_s, horizon)
    }

    /// Advances to `t_s` through every contact event on the way, no step
    /// passing `horizon` (the next kink); `false` when the run stopped at
    /// the first contact.
    fn integrate_smoothly_to(&mut self, t_s: f64, horizon: f64) -> Result<bool, SolveError> {
        let model = self.model;
        let Some(geometry) = model.contact.as_ref() else {
            self.integrator
                .advance_within(&self.equations, t_s, horizon)
                .map_err(self.failed())?;
            return Ok(true);
        };
        let law = model.contact_law.is_some();
        while self.integrator.t() < t_s {
            let watching = law || self.contact.is_none();
            if !watching {
                self.integrator
                    .advance_within(&self.equations, t_s, horizon)
                    .map_err(self.failed())?;
                break;
            }
            let (t_start, memo, generation) =
                (self.integrator.t(), &self.event_memo, self.generation);
            let pieces = &self.pieces;
            let free = pieces.iter().all(|p| *p == Piece::FREE);
            // RK4 evaluates at its step ends, DOP853 at least every
            // EVENT_SCAN_S along its dense output
            let spacing_s = self.dt_s.max(EVENT_SCAN_S);
            let reference = (free && self.gap_skip).then_some(&self.clearance_ref);
            let event = |t: f64, y: &[f64; N]| match memo.get() {
                // the same point as where the last advance ended, same pieces
                Some((tm, gen_m, g)) if t == t_start && tm == t && gen_m == generation => g,
                _ => {
                    let exact = || Self::event_value(model, geometry, pieces, y);
                    let g = Self::free_event_value(model, reference, y, spacing_s, exact);
                    if t == t_s {
                        memo.set(Some((t, generation, g)));
                    }
                    g
                }
            };
            // Without a law, watching must not change the trajectory: go on
            // through the contact on the usual steps.
            let at_event = if law || self.stop_at_contact {
                AtEvent::Stop
            } else {
                AtEvent::Continue
            };
            let hit = self
                .integrator
                .advance_watching(&self.equations, t_s, horizon, Some(event), at_event)
                .map_err(self.failed())?;
            let Some(hit) = hit else {
                break;
            };
            let state = state_of(&hit.y);
            // while every panel is free, the event is a contact's onset
            if self.contact.is_none() && !self.equations.touching {
                self.contact = Some(ContactEvent::at(model, geometry, hit.t, &state));
                if self.stop_at_contact {
                    self.stopped = true;
                    return Ok(false);
                }
            }
            // Under a law: every panel whose piece ended here (its event at
            // or below 0; two panels may end theirs at once) takes its next.
            if law {
                let values: Vec<f64> = (0..self.pieces.len())
                    .map(|i| Self::panel_event_value(model, geometry, i, self.pieces[i], &state))
                    .collect();
                let least = values.iter().copied().fold(f64::INFINITY, f64::min);
                let touching_before = self.equations.touching;
                for (i, value) in values.iter().enumerate() {
                    if *value > 0.0 && *value > least {
                        continue;
                    }
                    let before = self.pieces[i].mode;
                    let next = self.next_piece(geometry, i, &state);
                    self.pieces[i] = next;
                    self.equations.modes[i] = next.mode;
                    match (before, next.mode) {
                        (Mode::Free, Mode::Touching(_)) => {
                            self.panel_intervals[i].push((hit.t, None));
                        }
                        (Mode::Touching(_), Mode::Free) => {
                            if let Some(last) = self.panel_intervals[i].last_mut() {
                                last.1 = Some(hit.t);
                            }
                        }
                        _ => {}
                    }
                }
                self.generation += 1;
                let touching = self.equations.modes.iter().any(|m| *m != Mode::Free);
                self.equations.touching = touching;
                match (touching_before, touching) {
                    (false, true) => self.intervals.push((hit.t, None)),
                    (true, false) => {
                        if let Some(last) = self.intervals.last_mut() {
                            last.1 = Some(hit.t);
                        }
                    }
                    _ => {}
                }
            }
        }
        Ok(true)
    }
}

impl<I: Integrator<N>> Solver for AnalyticSolver<'_, I> {
    fn kind(&self) -> SolverKind {
        SolverKind::Analytic
    }

    fn contact(&self) -> Option<&ContactEvent> {
        self.contact.as_ref()
    }

    fn contact_intervals(&self) -> Vec<(f64, Option<f64>)> {
        self.intervals.clone()
    }

    fn panel_contact_intervals(&self) -> Vec<Vec<(f64, Option<f64>)>> {
        self.panel_intervals.clone()
    }

    fn contact_substeps(&self) -> u64 {
        self.integrator.limited_substeps()
    }

    fn advance_to(&mut self, t_s: f64) -> Result<Option<Sample>, SolveError> {
        if self.stopped || !self.integrate_to(t_s)? {
            return Ok(None);
        }
        // y' = (q̇, q̈): the sample's accelerations are the equations' own,
        // and the next step reuses them as its first stage.
        let keeping = Keeping {
            equations: &self.equations,
            trig: std::cell::Cell::new(None),
        };
        let dydt = self.integrator.derivative(&keeping);
        let accelerations = Accelerations {
            a1_m_per_s2: dydt[3],
            eps2_rad_per_s2: dydt[4],
            eps3_rad_per_s2: dydt[5],
        };
        let t = self.integrator.t();
        let mut state = self.state();
        if let Some(pulse) = self.model.base.pulse() {
            // the prescribed motion itself, exactly (the integrator
            // carries it to its own order alongside the angles)
            state.x1_m = pulse.x1_m(t);
            state.v1_m_per_s = pulse.v1_m_per_s(t);
        }
        let trig = keeping.trig.get().unwrap_or_else(|| Trig::of(&state));
        Ok(Some(
            Sample::new_with_trig(self.model, t, state, accelerations, &trig)
                .with_pulse_work(self.integrator.y()[6])
                .with_damped(self.integrator.y()[7]),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's occupant at `speed` with its panel moved by `dx` along
    /// x, without a law (the head passes through: the trajectory does not
    /// depend on the panel).
    fn model_with_panel_at(speed: f64, dx: f64) -> Model {
        let mut model = Model::from_scenario(&crate::scenario::Scenario::built_in());
        model.initial.v1_m_per_s = speed;
        model.with_first_panel_moved(dx)
    }

    /// Runs to 0.1 s at the paper's 1e-4 s outputs: the contact found and
    /// the states at the outputs.
    fn run<I: Integrator<N>>(
        mut solver: AnalyticSolver<'_, I>,
    ) -> (Option<ContactEvent>, Vec<State>) {
        let mut states = Vec::new();
        for k in 1..=1000 {
            let sample = solver.advance_to(k as f64 * 1e-4).unwrap().unwrap();
            states.push(sample.state);
        }
        (solver.contact().cloned(), states)
    }

    /// A fast head (30 m/s, twice the paper's) that barely grazes the
    /// panel: the panel placed so the least gap over RK4's step ends (where
    /// RK4 watches) is ±1e-9 m. The event function's bound must find the
    /// same onset to the bit as the clearance evaluated at every step (and
    /// DOP853 the same as without it), and RK4 must find the graze exactly
    /// where the least gap at a step end is ≤ 0.
    #[test]
    fn val_the_gap_bound_misses_no_grazing_onset() {
        let speed = 30.0;
        // the trajectory, with the panel out of reach
        let far = model_with_panel_at(speed, 10.0);
        let (none, states) = run(AnalyticSolver::new(&far, 1e-4));
        assert!(none.is_none());
        let least = |model: &Model| {
            let geometry = model.contact.as_ref().unwrap();
            states
                .iter()
                .map(|s| geometry.nearest(model.head_center_rel_m(s)).distance_m)
                .fold(f64::INFINITY, f64::min)
        };
        assert!(
            least(&model_with_panel_at(speed, 0.0)) < 0.0,
            "the head hits the paper's panel"
        );
        let mut grazed = 0;
        for offset in [-1e-6, -1e-9, 1e-9, 1e-6] {
            // the panel moved along x until the least gap is the offset
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if least(&model_with_panel_at(speed, mid)) < offset {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let model = model_with_panel_at(speed, hi);
            let g = least(&model);
            assert!(
                (g - offset).abs() < 1e-3 * offset.abs(),
                "least gap {g} for offset {offset}"
            );
            let (with, _) = run(AnalyticSolver::new(&model, 1e-4));
            let (without, _) = run(AnalyticSolver::new(&model, 1e-4).without_gap_skip());
            assert_eq!(with, without, "RK4, offset {offset}");
            assert_eq!(with.is_some(), g <= 0.0, "RK4 sees the graze: {g}");
            grazed += with.is_some() as usize;
            let dop = |skip: bool| {
                let solver = AnalyticSolver::dop853(&model, 1e-10, 1e-12);
                run(if skip {
                    solver
                } else {
                    solver.without_gap_skip()
                })
                .0
            };
            assert_eq!(dop(true), dop(false), "DOP853, offset {offset}");
        }
        assert_eq!(grazed, 2);
    }
}
