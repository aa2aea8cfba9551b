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

/// One classical RK4 step of size `h` from (t, y).
pub fn rk4_step<S: OdeSystem<N>, const N: usize>(
    system: &S,
    t: f64,
    y: &[f64; N],
    h: f64,
) -> [f64; N] {
    let k1 = system.derivative(t, y);
    let k2 = system.derivative(t + 0.5 * h, &axpy(y, 0.5 * h, &k1));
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

/// Advances y from `t0` to exactly `t1` in equal steps no longer than
/// `max_step`, so the last step lands on `t1` whether or not `max_step`
/// divides the span. Step times are computed as t0 + i·h, never summed.
pub fn rk4_advance<S: OdeSystem<N>, const N: usize>(
    system: &S,
    t0: f64,
    y: &[f64; N],
    t1: f64,
    max_step: f64,
) -> Result<[f64; N], OdeFailure> {
    if t1 <= t0 {
        return Ok(*y);
    }
    let n = steps_between(t0, t1, max_step);
    let h = (t1 - t0) / n as f64;
    let mut y = *y;
    for i in 0..n {
        let t = if i == 0 { t0 } else { t0 + i as f64 * h };
        let step = if i + 1 == n { t1 - t } else { h };
        y = rk4_step(system, t, &y, step);
        if !y.iter().all(|v| v.is_finite()) {
            return Err(OdeFailure::NonFinite { t });
        }
    }
    Ok(y)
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
        let y = rk4_advance(&Growth, 0.0, &[1.0], 1.0, 1e-3).unwrap();
        assert!((y[0] - 1f64.exp()).abs() < TOL, "y(1) = {} vs e", y[0]);
    }

    #[test]
    fn val_fourth_order_on_the_harmonic_oscillator() {
        // Error ∝ h⁴: halving h divides it by 16.
        let err = |h: f64| {
            let y = rk4_advance(&Oscillator, 0.0, &[1.0, 0.0], 2.0, h).unwrap();
            (y[0] - 2f64.cos()).abs()
        };
        let ratio = err(0.02) / err(0.01);
        assert!(
            (ratio - 16.0).abs() < 1.0,
            "error ratio {ratio}, expected 16"
        );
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
        let r = rk4_advance(&Blowup, 0.0, &[1.0], 1.0, 0.1);
        assert_eq!(r, Err(OdeFailure::NonFinite { t: 0.0 }));
    }
}
