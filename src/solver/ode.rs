//! A fixed-step classical Runge–Kutta (RK4) integrator that knows no physics:
//! it advances any first-order system y' = f(t, y) of N states.

/// A first-order ODE system y' = f(t, y).
pub trait OdeSystem<const N: usize> {
    fn derivative(&self, t: f64, y: &[f64; N]) -> [f64; N];
}

/// Why an integration stopped early.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OdeFailure {
    /// The state stopped being finite at the end of the step that began at `t`.
    NonFinite { t: f64 },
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

/// Fixed-step RK4 from a current point (t, y), which also keeps f(t, y) once
/// asked for, so a caller that samples the derivative at an output time pays
/// nothing extra: it is the next step's first stage.
#[derive(Clone, Debug)]
pub struct Rk4<const N: usize> {
    t: f64,
    y: [f64; N],
    max_step: f64,
    dydt: Option<[f64; N]>,
}

impl<const N: usize> Rk4<N> {
    pub fn new(t0: f64, y0: [f64; N], max_step: f64) -> Self {
        Rk4 {
            t: t0,
            y: y0,
            max_step,
            dydt: None,
        }
    }

    pub fn t(&self) -> f64 {
        self.t
    }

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
        if t1 <= self.t {
            return Ok(());
        }
        let t0 = self.t;
        let n = steps_between(t0, t1, self.max_step);
        let h = (t1 - t0) / n as f64;
        let mut y = self.y;
        let mut k1 = self.derivative(system);
        for i in 0..n {
            let t = t0 + i as f64 * h;
            let step = if i + 1 == n { t1 - t } else { h };
            if i > 0 {
                k1 = system.derivative(t, &y);
            }
            y = rk4_step(system, t, &y, &k1, step);
            if !y.iter().all(|v| v.is_finite()) {
                return Err(OdeFailure::NonFinite { t });
            }
        }
        self.t = t1;
        self.y = y;
        self.dydt = None;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = y, y(0) = 1: y(1) = e.
    struct Growth;
    impl OdeSystem<1> for Growth {
        fn derivative(&self, _t: f64, y: &[f64; 1]) -> [f64; 1] {
            [y[0]]
        }
    }

    /// y'' = −y as a first-order system: (cos t, −sin t).
    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        fn derivative(&self, _t: f64, y: &[f64; 2]) -> [f64; 2] {
            [y[1], -y[0]]
        }
    }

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
