//! A fixed-step classical Runge–Kutta (RK4) integrator that knows no physics:
//! it advances any first-order system y' = f(t, y) of N states. The
//! [`Integrator`] trait is the seam it shares with the adaptive
//! [`Dop853`](super::dop853::Dop853), so a caller is written once for both.

/// A first-order ODE system y' = f(t, y).
pub trait OdeSystem<const N: usize> {
    /// f(t, y): the derivative of the state at time t.
    fn derivative(&self, t: f64, y: &[f64; N]) -> [f64; N];

    /// The longest step a fixed-step integrator may take from (t, y) and
    /// stay stable: a force far stiffer than the rest (a contact) declares
    /// it while it acts, and [`Rk4`] splits a longer step into substeps
    /// (an adaptive integrator chooses its own steps). Infinite by default.
    fn step_limit(&self, _t: f64, _y: &[f64; N]) -> f64 {
        f64::INFINITY
    }

    /// How many of the states, the first ones, an adaptive integrator
    /// controls its error on: all by default; a system whose last states
    /// are quadratures of the others (integrals riding along, which the
    /// motion does not depend on) may leave them out.
    fn error_controlled(&self) -> usize {
        N
    }
}

/// Why an integration stopped early.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OdeFailure {
    /// The state stopped being finite at the end of the step that began at `t`.
    NonFinite { t: f64 },
    /// An adaptive integrator needed a step below its smallest, `h`, at `t`
    /// to meet its tolerances.
    StepTooSmall { t: f64, h: f64 },
    /// An adaptive integrator took its most steps (`steps`) before `t`.
    TooManySteps { t: f64, steps: u64 },
    /// The system's step limit at `t` was `limit`, shorter than
    /// [`MAX_SUBSTEPS`] substeps of the step.
    StepLimit { t: f64, limit: f64 },
}

fn axpy<const N: usize>(y: &[f64; N], h: f64, k: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|i| y[i] + h * k[i])
}

/// One classical RK4 step of size `h` from (t, y), given k1 = f(t, y).
pub fn rk4_step<S: OdeSystem<N>, const N: usize>(
    system: &S,
    t: f64,
    y: &[f64; N],
    k1: &[f64; N],
    h: f64,
) -> [f64; N] {
    let k2 = system.derivative(t + 0.5 * h, &axpy(y, 0.5 * h, k1));
    let k3 = system.derivative(t + 0.5 * h, &axpy(y, 0.5 * h, &k2));
    let k4 = system.derivative(t + h, &axpy(y, h, &k3));
    std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]))
}

/// How many equal steps of at most `max_step` cover `[t0, t1]`.
///
/// A span that is a whole number of steps up to round-off (1e-9 of a step)
/// takes exactly that number, not one more.
pub fn steps_between(t0: f64, t1: f64, max_step: f64) -> u64 {
    let ratio = (t1 - t0) / max_step;
    (ratio - 1e-9).ceil().max(1.0) as u64
}

/// Where an event function g(t, y) crossed from positive to zero or below.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event<const N: usize> {
    /// The event's time.
    pub t: f64,
    /// The state there.
    pub y: [f64; N],
}

/// Time resolution of event refinement [in the system's time unit].
pub const EVENT_TOL: f64 = 1e-12;

/// What to do at an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AtEvent {
    /// Report it and go on to the target time on the usual steps, so that
    /// watching for an event never changes the trajectory.
    Continue,
    /// Report it and stop there: the integrator's point becomes the event.
    Stop,
}

/// The root in s ∈ (0, h] of g(s), given g(0) > 0 ≥ g(h), by the Illinois
/// variant of regula falsi (superlinear, and the bracket always holds).
pub(crate) fn bracketed_root(
    mut g: impl FnMut(f64) -> f64,
    g0: f64,
    h: f64,
    gh: f64,
    tol: f64,
) -> f64 {
    let (mut a, mut ga, mut b, mut gb) = (0.0, g0, h, gh);
    let mut side = 0i8;
    for _ in 0..200 {
        if b - a <= tol || gb == 0.0 {
            break;
        }
        let c = (a * gb - b * ga) / (gb - ga);
        let c = if c > a && c < b { c } else { 0.5 * (a + b) };
        let gc = g(c);
        if gc > 0.0 {
            a = c;
            ga = gc;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = c;
            gb = gc;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    b
}

/// A one-step integrator advancing from its current point (t, y).
///
/// `advance_watching(system, t1, horizon, event, at_event)` moves the point
/// to exactly `t1`; no step ends beyond `horizon` (≥ `t1`: a kink of the
/// system's right-hand side), and a step that reaches it ends on it. An
/// integrator with dense output may step past `t1` (up to `horizon`) and
/// give the point there by interpolation; a fixed-step one lands on `t1`.
/// The event function g is watched as [`Rk4::advance_watching`] describes:
/// the first crossing from g > 0 to g ≤ 0, refined to [`EVENT_TOL`] on the
/// integrator's own trajectory; with [`AtEvent::Stop`] the point becomes
/// the event and the next step starts there afresh (the system may change).
pub trait Integrator<const N: usize> {
    /// The current time.
    fn t(&self) -> f64;
    /// The current state.
    fn y(&self) -> &[f64; N];
    /// f(t, y) at the current point (computed at most once).
    fn derivative<S: OdeSystem<N>>(&mut self, system: &S) -> [f64; N];
    /// Forgets every f(t, y) kept for the current point: the system changed
    /// there (a jump of a prescribed input), so the next step evaluates it
    /// afresh on the new side.
    fn forget_derivative(&mut self);
    /// Advances to `t1`, taking steps no longer than `horizon`; with an `event`
    /// g(t, y), stops instead where g changes sign on the way.
    fn advance_watching<S: OdeSystem<N>, G: Fn(f64, &[f64; N]) -> f64>(
        &mut self,
        system: &S,
        t1: f64,
        horizon: f64,
        event: Option<G>,
        at_event: AtEvent,
    ) -> Result<Option<Event<N>>, OdeFailure>;
    /// Substeps taken so far where a step was split to keep within the
    /// system's [`OdeSystem::step_limit`] (0 for an adaptive integrator).
    fn limited_substeps(&self) -> u64 {
        0
    }
    /// [`advance_watching`](Self::advance_watching) with no event.
    fn advance_within<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        t1: f64,
        horizon: f64,
    ) -> Result<(), OdeFailure> {
        self.advance_watching(
            system,
            t1,
            horizon,
            None::<fn(f64, &[f64; N]) -> f64>,
            AtEvent::Continue,
        )
        .map(|_| ())
    }
}

impl<const N: usize> Integrator<N> for Rk4<N> {
    fn t(&self) -> f64 {
        self.t
    }
    fn y(&self) -> &[f64; N] {
        &self.y
    }
    fn derivative<S: OdeSystem<N>>(&mut self, system: &S) -> [f64; N] {
        Rk4::derivative(self, system)
    }
    fn limited_substeps(&self) -> u64 {
        self.substeps
    }
    fn forget_derivative(&mut self) {
        self.dydt = None;
    }
    /// RK4 lands every step sequence on `t1`, so `horizon` changes nothing.
    fn advance_watching<S: OdeSystem<N>, G: Fn(f64, &[f64; N]) -> f64>(
        &mut self,
        system: &S,
        t1: f64,
        _horizon: f64,
        event: Option<G>,
        at_event: AtEvent,
    ) -> Result<Option<Event<N>>, OdeFailure> {
        Rk4::advance_watching(self, system, t1, event, at_event)
    }
}

/// Fixed-step RK4 from a current point (t, y), which also keeps f(t, y) once
/// asked for, so a caller that samples the derivative at an output time pays
/// nothing extra: it is the next step's first stage.
#[derive(Clone, Debug)]
pub struct Rk4<const N: usize> {
    t: f64,
    y: [f64; N],
    max_step: f64,
    dydt: Option<[f64; N]>,
    /// Substeps taken in steps split by the system's step limit.
    substeps: u64,
}

/// The most substeps one step may be split into by the system's step
/// limit: beyond it the limit is not a stiffness a step can follow.
pub const MAX_SUBSTEPS: u64 = 1 << 16;

impl<const N: usize> Rk4<N> {
    /// An RK4 integrator starting at (t0, y0), whose steps are no longer than
    /// `max_step`.
    pub fn new(t0: f64, y0: [f64; N], max_step: f64) -> Self {
        Rk4 {
            t: t0,
            y: y0,
            max_step,
            dydt: None,
            substeps: 0,
        }
    }

    /// The current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The current state.
    pub fn y(&self) -> &[f64; N] {
        &self.y
    }

    /// f(t, y) at the current point (computed once).
    pub fn derivative<S: OdeSystem<N>>(&mut self, system: &S) -> [f64; N] {
        *self
            .dydt
            .get_or_insert_with(|| system.derivative(self.t, &self.y))
    }

    /// Advances to exactly `t1` in equal steps no longer than `max_step`, so
    /// the last step lands on `t1` whether or not `max_step` divides the span.
    /// Step times are t0 + i·h, never summed.
    pub fn advance_to<S: OdeSystem<N>>(&mut self, system: &S, t1: f64) -> Result<(), OdeFailure> {
        self.advance_watching(
            system,
            t1,
            None::<fn(f64, &[f64; N]) -> f64>,
            AtEvent::Continue,
        )
        .map(|_| ())
    }

    /// As [`advance_to`](Self::advance_to), also watching the event function
    /// g(t, y) at every step. The first crossing from g > 0 to g ≤ 0 is
    /// refined to [`EVENT_TOL`] along the integrator's own trajectory: a
    /// root of g(t + s, RK4 step of size s from the step's start).
    pub fn advance_watching<S: OdeSystem<N>, G: Fn(f64, &[f64; N]) -> f64>(
        &mut self,
        system: &S,
        t1: f64,
        event: Option<G>,
        at_event: AtEvent,
    ) -> Result<Option<Event<N>>, OdeFailure> {
        if t1 <= self.t {
            return Ok(None);
        }
        let t0 = self.t;
        let n = steps_between(t0, t1, self.max_step);
        let h = (t1 - t0) / n as f64;
        let mut y = self.y;
        let mut k1 = self.derivative(system);
        let mut g = event.as_ref().map(|g| g(t0, &y));
        let mut found = None;
        for i in 0..n {
            let t = t0 + i as f64 * h;
            let step = if i + 1 == n { t1 - t } else { h };
            if i > 0 {
                k1 = system.derivative(t, &y);
            }
            if system.step_limit(t, &y) < step {
                // a stiff force acts: this step in substeps within its limit
                let t_next = if i + 1 == n {
                    t1
                } else {
                    t0 + (i + 1) as f64 * h
                };
                match self.substeps_across(system, (t, t_next), y, k1, &event, g, at_event)? {
                    Substepped::Stopped(hit) => return Ok(Some(hit)),
                    Substepped::Reached {
                        y: y_next,
                        g: g1,
                        hit,
                    } => {
                        y = y_next;
                        g = g1;
                        found = found.or(hit);
                    }
                }
                continue;
            }
            let y_next = rk4_step(system, t, &y, &k1, step);
            if !y_next.iter().all(|v| v.is_finite()) {
                return Err(OdeFailure::NonFinite { t });
            }
            if let (Some(event), Some(g0)) = (&event, g) {
                let t_next = if i + 1 == n {
                    t1
                } else {
                    t0 + (i + 1) as f64 * h
                };
                let g1 = event(t_next, &y_next);
                if found.is_none() && g0 > 0.0 && g1 <= 0.0 {
                    let at = |s: f64| rk4_step(system, t, &y, &k1, s);
                    let s = bracketed_root(|s| event(t + s, &at(s)), g0, step, g1, EVENT_TOL);
                    let hit = Event { t: t + s, y: at(s) };
                    if at_event == AtEvent::Stop {
                        self.t = hit.t;
                        self.y = hit.y;
                        self.dydt = None;
                        return Ok(Some(hit));
                    }
                    found = Some(hit);
                }
                g = Some(g1);
            }
            y = y_next;
        }
        self.t = t1;
        self.y = y;
        self.dydt = None;
        Ok(found)
    }
}

/// How a step split into substeps ended.
enum Substepped<const N: usize> {
    /// At an event, with [`AtEvent::Stop`]: the integrator's point is there.
    Stopped(Event<N>),
    /// At the step's end: the state, the event function there, and an event
    /// passed on the way (with [`AtEvent::Continue`]).
    Reached {
        y: [f64; N],
        g: Option<f64>,
        hit: Option<Event<N>>,
    },
}

impl<const N: usize> Rk4<N> {
    /// One step from (t0, y) to t1 in equal substeps no longer than the
    /// system's step limit, the limit asked again at each substep's start
    /// (a force that stiffens as it acts splits the rest further, by
    /// powers of two); the event watched as in
    /// [`advance_watching`](Self::advance_watching).
    #[allow(clippy::too_many_arguments)]
    fn substeps_across<S: OdeSystem<N>, G: Fn(f64, &[f64; N]) -> f64>(
        &mut self,
        system: &S,
        (t0, t1): (f64, f64),
        mut y: [f64; N],
        mut k1: [f64; N],
        event: &Option<G>,
        mut g: Option<f64>,
        at_event: AtEvent,
    ) -> Result<Substepped<N>, OdeFailure> {
        let span = t1 - t0;
        let limit = system.step_limit(t0, &y);
        let too_stiff = |t: f64, limit: f64| OdeFailure::StepLimit { t, limit };
        if span / limit > MAX_SUBSTEPS as f64 {
            return Err(too_stiff(t0, limit));
        }
        let mut n = (span / limit).ceil().max(2.0) as u64;
        let mut j = 0u64;
        let mut found = None;
        while j < n {
            let t = t0 + span * (j as f64 / n as f64);
            if j > 0 {
                k1 = system.derivative(t, &y);
                // stiffened: split what is left twice as fine
                let limit = system.step_limit(t, &y);
                while limit < span / n as f64 {
                    if n >= MAX_SUBSTEPS {
                        return Err(too_stiff(t, limit));
                    }
                    n *= 2;
                    j *= 2;
                }
            }
            let t_next = if j + 1 == n {
                t1
            } else {
                t0 + span * ((j + 1) as f64 / n as f64)
            };
            let step = t_next - t;
            let y_next = rk4_step(system, t, &y, &k1, step);
            self.substeps += 1;
            if !y_next.iter().all(|v| v.is_finite()) {
                return Err(OdeFailure::NonFinite { t });
            }
            if let (Some(event), Some(g0)) = (event, g) {
                let g1 = event(t_next, &y_next);
                if found.is_none() && g0 > 0.0 && g1 <= 0.0 {
                    let at = |s: f64| rk4_step(system, t, &y, &k1, s);
                    let s = bracketed_root(|s| event(t + s, &at(s)), g0, step, g1, EVENT_TOL);
                    let hit = Event { t: t + s, y: at(s) };
                    if at_event == AtEvent::Stop {
                        self.t = hit.t;
                        self.y = hit.y;
                        self.dydt = None;
                        return Ok(Substepped::Stopped(hit));
                    }
                    found = Some(hit);
                }
                g = Some(g1);
            }
            y = y_next;
            j += 1;
        }
        Ok(Substepped::Reached { y, g, hit: found })
    }
}

/// Systems with closed-form solutions, for the integrators' tests.
#[cfg(test)]
pub(crate) mod test_systems {
    use super::OdeSystem;

    /// y' = y, y(0) = 1: y(t) = eᵗ.
    pub struct Growth;
    impl OdeSystem<1> for Growth {
        fn derivative(&self, _t: f64, y: &[f64; 1]) -> [f64; 1] {
            [y[0]]
        }
    }

    /// y'' = −y as a first-order system: (cos t, −sin t).
    pub struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        fn derivative(&self, _t: f64, y: &[f64; 2]) -> [f64; 2] {
            [y[1], -y[0]]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_systems::{Growth, Oscillator};
    use super::*;

    #[test]
    fn val_exponential_growth_matches_closed_form() {
        const TOL: f64 = 1e-12;
        let mut rk = Rk4::new(0.0, [1.0], 1e-3);
        rk.advance_to(&Growth, 1.0).unwrap();
        assert!(
            (rk.y()[0] - 1f64.exp()).abs() < TOL,
            "y(1) = {} vs e",
            rk.y()[0]
        );
    }

    /// y' = −λ·y, stiff against the step (h·λ = 100, far past RK4's
    /// 2.785), declaring its limit √2/λ.
    struct StiffDecay {
        lambda: f64,
        declares: bool,
    }
    impl OdeSystem<1> for StiffDecay {
        fn derivative(&self, _t: f64, y: &[f64; 1]) -> [f64; 1] {
            [-self.lambda * y[0]]
        }
        fn step_limit(&self, _t: f64, _y: &[f64; 1]) -> f64 {
            if self.declares {
                std::f64::consts::SQRT_2 / self.lambda
            } else {
                f64::INFINITY
            }
        }
    }

    #[test]
    fn val_rk4_substeps_within_the_systems_step_limit() {
        let (lambda, h) = (1e4, 1e-2);
        let run = |declares: bool| {
            let mut rk = Rk4::new(0.0, [1.0], h);
            let r = rk.advance_to(&StiffDecay { lambda, declares }, 1e-3 * 50.0);
            (r, rk.y()[0], rk.limited_substeps())
        };
        // without the limit the step diverges (|R(−100)| ≈ 3.9e6 a step)
        let (_, wild, n) = run(false);
        assert!(wild.abs() > 1e6 && n == 0, "{wild} {n}");
        // with it: ⌈100/√2⌉ = 71 substeps a step, each multiplying by RK4's
        // R(−1.408) ≈ 0.282 (e^(−1.408) ≈ 0.245): stable, decaying,
        // never changing sign
        let (r, y, n) = run(true);
        assert!(r.is_ok());
        assert_eq!(n, 5 * 71, "substeps over 5 steps");
        assert!(y > 0.0 && y < 1e-150, "decayed: {y}");
        // one step alone, against the closed form
        let mut rk = Rk4::new(0.0, [1.0], h);
        rk.advance_to(
            &StiffDecay {
                lambda,
                declares: true,
            },
            h,
        )
        .unwrap();
        let exact = (-lambda * h).exp();
        let per_substep: f64 = {
            let z = -lambda * h / 71.0;
            1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0
        };
        assert!(
            (rk.y()[0] / per_substep.powi(71) - 1.0).abs() < 1e-9,
            "71 RK4 substeps of h/71: {} vs {}",
            rk.y()[0],
            per_substep.powi(71)
        );
        assert!(
            rk.y()[0] > 0.0 && exact > 0.0,
            "stable: the sign never flips"
        );
    }

    #[test]
    fn val_fourth_order_on_the_harmonic_oscillator() {
        // Error ∝ h⁴: halving h divides it by 16.
        let err = |h: f64| {
            let mut rk = Rk4::new(0.0, [1.0, 0.0], h);
            rk.advance_to(&Oscillator, 2.0).unwrap();
            (rk.y()[0] - 2f64.cos()).abs()
        };
        let ratio = err(0.02) / err(0.01);
        assert!(
            (ratio - 16.0).abs() < 1.0,
            "error ratio {ratio}, expected 16"
        );
    }

    #[test]
    fn advancing_in_pieces_equals_advancing_at_once_on_the_same_steps() {
        let mut whole = Rk4::new(0.0, [1.0, 0.0], 0.01);
        whole.advance_to(&Oscillator, 1.0).unwrap();
        let mut pieces = Rk4::new(0.0, [1.0, 0.0], 0.01);
        for k in 1..=10 {
            pieces.derivative(&Oscillator); // sampled, then reused as k1
            pieces.advance_to(&Oscillator, k as f64 * 0.1).unwrap();
        }
        assert!((whole.y()[0] - pieces.y()[0]).abs() < 1e-15);
        assert_eq!(pieces.t(), 1.0);
    }

    #[test]
    fn val_event_time_of_the_oscillator_crossing_zero() {
        // cos t crosses zero at π/2: found along RK4's trajectory, whose
        // own phase error at h = 1e-3 (≈ h⁴·t/120 ≈ 1e-14) is far below the
        // tolerance asked here (at h = 1e-2 it is 1.3e-10, and shows).
        let mut rk = Rk4::new(0.0, [1.0, 0.0], 1e-3);
        let event = rk
            .advance_watching(
                &Oscillator,
                3.0,
                Some(|_t: f64, y: &[f64; 2]| y[0]),
                AtEvent::Continue,
            )
            .unwrap()
            .expect("an event");
        assert!(
            (event.t - std::f64::consts::FRAC_PI_2).abs() < 1e-10,
            "t = {}",
            event.t
        );
        assert!(event.y[0].abs() < 1e-11);
        assert_eq!(rk.t(), 3.0, "went on to the target");
        // watching does not change the trajectory
        let mut plain = Rk4::new(0.0, [1.0, 0.0], 1e-3);
        plain.advance_to(&Oscillator, 3.0).unwrap();
        assert_eq!(plain.y(), rk.y());
        // stopping leaves the integrator at the event
        let mut stop = Rk4::new(0.0, [1.0, 0.0], 0.01);
        let hit = stop
            .advance_watching(
                &Oscillator,
                3.0,
                Some(|_t: f64, y: &[f64; 2]| y[0]),
                AtEvent::Stop,
            )
            .unwrap()
            .unwrap();
        assert_eq!((stop.t(), *stop.y()), (hit.t, hit.y));
    }

    #[test]
    fn only_crossings_into_the_event_count() {
        // y[0] = cos t starts positive; a crossing from ≤ 0 to > 0 is not an event
        let mut rk = Rk4::new(0.0, [-1.0, 0.0], 0.01);
        let e = rk
            .advance_watching(
                &Oscillator,
                3.0,
                Some(|_t: f64, y: &[f64; 2]| y[0]),
                AtEvent::Continue,
            )
            .unwrap();
        assert_eq!(e, None);
    }

    #[test]
    fn last_step_lands_exactly_on_the_end() {
        assert_eq!(steps_between(0.0, 1.0, 0.3), 4);
        assert_eq!(steps_between(0.0, 1e-4, 1e-5), 10);
        assert_eq!(steps_between(0.0, 0.1, 0.1), 1);
        assert_eq!(steps_between(0.3, 0.30000000001, 1.0), 1);
    }

    #[test]
    fn non_finite_state_is_reported_with_its_time() {
        struct Blowup;
        impl OdeSystem<1> for Blowup {
            fn derivative(&self, _t: f64, y: &[f64; 1]) -> [f64; 1] {
                [y[0] * y[0] * 1e300]
            }
        }
        let r = Rk4::new(0.0, [1.0], 0.1).advance_to(&Blowup, 1.0);
        assert_eq!(r, Err(OdeFailure::NonFinite { t: 0.0 }));
    }
}

/// The contact law integrated by our RK4 (the tests live with the solver,
/// which the model's law does not import).
#[cfg(test)]
mod contact_law_tests {
    use super::{AtEvent, OdeSystem, Rk4};
    use crate::model::contact::law::{Branch, ContactLaw};

    /// A point mass m at speed v hitting the law's surface at x = 0 (x > 0 is
    /// penetration), integrated by our RK4 with the contact's events.
    struct PointMass {
        law: ContactLaw,
        m: f64,
        branch: Branch,
    }

    impl OdeSystem<2> for PointMass {
        fn derivative(&self, _t: f64, y: &[f64; 2]) -> [f64; 2] {
            [
                y[1],
                -self.law.normal_force_n(y[0], y[1], self.branch) / self.m,
            ]
        }
    }

    fn law(k: f64, c: f64, u: f64) -> ContactLaw {
        ContactLaw {
            stiffness_n_per_m: k,
            exponent: 1.0,
            damping_n_s_per_m: c,
            unloading: u,
            friction: 0.0,
        }
    }

    /// (contact time, peak force, rebound speed) of a mass hitting at v.
    fn impact(law: ContactLaw, m: f64, v: f64) -> (f64, f64, f64) {
        let mut sys = PointMass {
            law,
            m,
            branch: Branch::Loading,
        };
        // start in contact at x = 0 moving in: loading until ẋ = 0, then
        // unloading until x = 0
        let mut rk = Rk4::new(0.0, [0.0, v], 1e-6);
        let turn = rk
            .advance_watching(&sys, 1.0, Some(|_t: f64, y: &[f64; 2]| y[1]), AtEvent::Stop)
            .unwrap()
            .expect("the mass stops");
        let peak = sys.law.normal_force_n(turn.y[0], 0.0, Branch::Loading);
        sys.branch = Branch::Unloading;
        let out = rk
            .advance_watching(&sys, 1.0, Some(|_t: f64, y: &[f64; 2]| y[0]), AtEvent::Stop)
            .unwrap()
            .expect("the mass leaves");
        (out.t, peak, -out.y[1])
    }

    #[test]
    fn val_linear_spring_contact_time_and_peak_force() {
        let (k, m, v) = (2.0e5, 5.5, 7.0);
        let (t, peak, rebound) = impact(law(k, 0.0, 1.0), m, v);
        let t_exact = std::f64::consts::PI * (m / k).sqrt();
        assert!(
            (t / t_exact - 1.0).abs() < 1e-9,
            "contact time {t} vs π√(m/k) = {t_exact}"
        );
        assert!(
            (peak / (v * (k * m).sqrt()) - 1.0).abs() < 1e-9,
            "peak force {peak}"
        );
        assert!(
            (rebound / v - 1.0).abs() < 1e-9,
            "elastic: rebound at the impact speed"
        );
    }

    #[test]
    fn val_hysteresis_and_damping_dissipate() {
        let (k, m, v) = (2.0e5, 5.5, 7.0);
        // unloading at u·k: the rebound speed is √u·v (energy u·½mv²)
        let (_, _, rebound) = impact(law(k, 0.0, 0.5), m, v);
        assert!(
            (rebound / (v * 0.5f64.sqrt()) - 1.0).abs() < 1e-9,
            "rebound {rebound}"
        );
        // damping while loading loses energy; the force is never tensile
        let damped = law(k, 200.0, 1.0);
        let (_, _, rebound) = impact(damped, m, v);
        assert!(rebound < v, "damping dissipates: {rebound}");
        assert_eq!(
            damped.normal_force_n(0.01, -50.0, Branch::Unloading),
            0.01 * k
        );
        assert_eq!(damped.normal_force_n(-0.01, 5.0, Branch::Loading), 0.0);
    }
}
