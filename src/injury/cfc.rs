//! SAE J211-1 / ISO 6487 channel frequency class (CFC) filters: a 2-pole
//! Butterworth recursion run once forward and once backward (zero phase),
//! with the coefficients of `shared/notes/crash-conventions.md`.
//!
//! Start-up is not fixed by the standard; here each pass starts from rest at
//! the first sample's value (the recursion's history is filled with it), so a
//! constant signal passes unchanged. Values differ between tools only near
//! the ends; J211 asks for pre-event data ahead of the event.
//!
//! **Why it is written here**: the filter is the standard's own recipe (its
//! coefficients from the CFC, the forward–backward passes, the start-up
//! rule), a short recursion, and the figure a regulation judges depends
//! on exactly these choices; a general filter-design crate would give a
//! Butterworth of its own pre-warping and start-up, to be re-checked against
//! J211 anyway. It is checked against the published coefficients and the
//! exact response at DC and at the corner (this module's tests).

/// The channel frequency classes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cfc {
    /// CFC 1000 (head acceleration for the HIC).
    Cfc1000,
    /// CFC 600.
    Cfc600,
    /// CFC 180.
    Cfc180,
    /// CFC 60.
    Cfc60,
}

impl Cfc {
    /// Every channel frequency class, highest first.
    pub const ALL: [Cfc; 4] = [Cfc::Cfc1000, Cfc::Cfc600, Cfc::Cfc180, Cfc::Cfc60];

    /// The class number as SAE J211 names it: 1000, 600, 180 or 60 \[Hz\].
    pub fn class(self) -> f64 {
        match self {
            Cfc::Cfc1000 => 1000.0,
            Cfc::Cfc600 => 600.0,
            Cfc::Cfc180 => 180.0,
            Cfc::Cfc60 => 60.0,
        }
    }

    /// The class of that number as written (`"1000"`, `"600"`, `"180"`, `"60"`), if any.
    pub fn from_class(class: &str) -> Option<Cfc> {
        Cfc::ALL
            .into_iter()
            .find(|c| c.class().to_string() == class)
    }
}

/// The recursion Y\[n\] = a0·X\[n\] + a1·X\[n−1\] + a2·X\[n−2\] + b1·Y\[n−1\] + b2·Y\[n−2\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// Coefficient of X\[n\].
    pub a0: f64,
    /// Coefficient of X\[n−1\].
    pub a1: f64,
    /// Coefficient of X\[n−2\].
    pub a2: f64,
    /// Coefficient of Y\[n−1\].
    pub b1: f64,
    /// Coefficient of Y\[n−2\].
    pub b2: f64,
}

impl Coefficients {
    /// J211's design: ωd = 2π·CFC·2.0775, ωa = tan(ωd·T/2),
    /// D = 1 + √2·ωa + ωa², a0 = ωa²/D, a1 = 2·a0, a2 = a0,
    /// b1 = −2(ωa² − 1)/D, b2 = (−1 + √2·ωa − ωa²)/D.
    pub fn new(cfc: Cfc, sample_period_s: f64) -> Coefficients {
        let wd = std::f64::consts::TAU * cfc.class() * 2.0775;
        let wa = (wd * sample_period_s / 2.0).tan();
        let s2 = std::f64::consts::SQRT_2;
        let d = 1.0 + s2 * wa + wa * wa;
        let a0 = wa * wa / d;
        Coefficients {
            a0,
            a1: 2.0 * a0,
            a2: a0,
            b1: -2.0 * (wa * wa - 1.0) / d,
            b2: (-1.0 + s2 * wa - wa * wa) / d,
        }
    }

    /// The zero-phase filter: forward, then backward.
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let [y] = self.filter_many([x]);
        y
    }

    /// [`filter`](Self::filter) of `N` channels of one length at once, each
    /// by the same operations in the same order (the same bits): a pass's
    /// recursion is a chain of dependent multiply-adds, and channels side
    /// by side run in each other's latency.
    ///
    /// # Panics
    /// When the channels' lengths differ.
    pub fn filter_many<const N: usize>(&self, xs: [&[f64]; N]) -> [Vec<f64>; N] {
        let n = xs.first().map_or(0, |x| x.len());
        assert!(xs.iter().all(|x| x.len() == n), "channels of one length");
        if n == 0 {
            return std::array::from_fn(|_| Vec::new());
        }
        // one pass's step: y0 from x0 and the state (x1, x2, y1, y2)
        let step = |state: &mut [f64; 4], x0: f64| {
            let [x1, x2, y1, y2] = *state;
            let y0 = self.a0 * x0 + self.a1 * x1 + self.a2 * x2 + self.b1 * y1 + self.b2 * y2;
            *state = [x0, x1, y0, y1];
            y0
        };
        // forward, each pass started at rest at its first value
        let mut out: [Vec<f64>; N] = std::array::from_fn(|_| Vec::with_capacity(n));
        let mut states: [[f64; 4]; N] = std::array::from_fn(|c| [xs[c][0]; 4]);
        // (indexed: the channels advance in lockstep, sample i of each)
        #[allow(clippy::needless_range_loop)]
        for i in 0..n {
            for c in 0..N {
                let y0 = step(&mut states[c], xs[c][i]);
                out[c].push(y0);
            }
        }
        // backward over the forward pass's output, in place
        let mut states: [[f64; 4]; N] = std::array::from_fn(|c| [out[c][n - 1]; 4]);
        for i in (0..n).rev() {
            for c in 0..N {
                out[c][i] = step(&mut states[c], out[c][i]);
            }
        }
        out
    }

    /// The magnitude of one pass's frequency response at `f_hz`.
    pub fn gain(&self, f_hz: f64, sample_period_s: f64) -> f64 {
        let w = std::f64::consts::TAU * f_hz * sample_period_s;
        let (c1, s1, c2, s2) = (w.cos(), -w.sin(), (2.0 * w).cos(), -(2.0 * w).sin());
        let num = (
            self.a0 + self.a1 * c1 + self.a2 * c2,
            self.a1 * s1 + self.a2 * s2,
        );
        let den = (
            1.0 - self.b1 * c1 - self.b2 * c2,
            -self.b1 * s1 - self.b2 * s2,
        );
        (num.0.hypot(num.1)) / (den.0.hypot(den.1))
    }
}

/// A sampling too slow for a class: the filter's design frequency 2.0775·CFC
/// is at or above the Nyquist frequency, where its coefficients no longer
/// describe a low-pass filter (at 1 kHz CFC 1000 cuts a 100 Hz component by
/// 40 %; at 3 kHz it is unstable).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TooSlow {
    /// The sampling rate \[Hz\].
    pub rate_hz: f64,
    /// The class asked for (its number).
    pub class: f64,
    /// The least rate the filter can work at: twice the design frequency.
    pub needed_hz: f64,
    /// J211's advice: at least 10·CFC.
    pub advised_hz: f64,
}

impl std::fmt::Display for TooSlow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "sampled at {:.0} Hz, too slow for CFC {}: the filter needs more than {:.0} Hz (J211 asks for at least {:.0} Hz)",
            self.rate_hz, self.class, self.needed_hz, self.advised_hz
        )
    }
}

/// The coefficients of `cfc` at `sample_period_s`, or why that sampling
/// cannot carry the class: the one rule of `occupant filter`, `occupant hic`
/// and a pulse table's `cfc`.
pub fn checked(cfc: Cfc, sample_period_s: f64) -> Result<Coefficients, TooSlow> {
    let design = 2.0775 * cfc.class();
    // (a NaN period is refused too)
    let carried = design * sample_period_s < 0.5;
    if !carried {
        return Err(TooSlow {
            rate_hz: 1.0 / sample_period_s,
            class: cfc.class(),
            needed_hz: 2.0 * design,
            advised_hz: 10.0 * cfc.class(),
        });
    }
    Ok(Coefficients::new(cfc, sample_period_s))
}

/// Filters a channel sampled every `sample_period_s` with `cfc`.
pub fn filter(cfc: Cfc, sample_period_s: f64, x: &[f64]) -> Vec<f64> {
    Coefficients::new(cfc, sample_period_s).filter(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    const COEFF_TOL: f64 = 1e-6;

    /// The filter as first written, one channel at a time (a pass, the
    /// output reversed, a pass, reversed back): the oracle of
    /// [`Coefficients::filter_many`].
    fn filter_one_by_one(c: &Coefficients, x: &[f64]) -> Vec<f64> {
        let pass = |x: &[f64]| -> Vec<f64> {
            let Some(&first) = x.first() else {
                return Vec::new();
            };
            let (mut x1, mut x2, mut y1, mut y2) = (first, first, first, first);
            x.iter()
                .map(|&x0| {
                    let y0 = c.a0 * x0 + c.a1 * x1 + c.a2 * x2 + c.b1 * y1 + c.b2 * y2;
                    (x2, x1, y2, y1) = (x1, x0, y1, y0);
                    y0
                })
                .collect()
        };
        let mut y = pass(x);
        y.reverse();
        let mut z = pass(&y);
        z.reverse();
        z
    }

    #[test]
    fn val_channels_filtered_side_by_side_are_the_bits_of_one_by_one() {
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut noise = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for cfc in [Cfc::Cfc60, Cfc::Cfc180, Cfc::Cfc600, Cfc::Cfc1000] {
            let c = Coefficients::new(cfc, 1e-4);
            for n in [0usize, 1, 2, 3, 17, 1001] {
                let channels: Vec<Vec<f64>> = (0..3)
                    .map(|k| {
                        (0..n)
                            .map(|i| 1e3 * (i as f64 * 0.01 * (k + 1) as f64).sin() + noise())
                            .collect()
                    })
                    .collect();
                let want: Vec<Vec<f64>> =
                    channels.iter().map(|x| filter_one_by_one(&c, x)).collect();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                let [a] = c.filter_many([&channels[0]]);
                assert_eq!(bits(&a), bits(&want[0]), "{cfc:?} n = {n}, one");
                let [a, b] = c.filter_many([&channels[0], &channels[1]]);
                assert_eq!((bits(&a), bits(&b)), (bits(&want[0]), bits(&want[1])));
                let [a, b, d] = c.filter_many([&channels[0], &channels[1], &channels[2]]);
                assert_eq!(
                    [bits(&a), bits(&b), bits(&d)],
                    [bits(&want[0]), bits(&want[1]), bits(&want[2])],
                    "{cfc:?} n = {n}, three"
                );
            }
        }
    }

    #[test]
    fn val_coefficients_match_the_published_values() {
        let c = Coefficients::new(Cfc::Cfc1000, 1e-4);
        for (got, want, name) in [
            (c.a0, 0.219231, "a0"),
            (c.b1, 0.311897, "b1"),
            (c.b2, -0.188822, "b2"),
        ] {
            assert!(
                (got - want).abs() < COEFF_TOL,
                "CFC 1000 {name}: {got} vs {want}"
            );
        }
        let c = Coefficients::new(Cfc::Cfc180, 1e-4);
        for (got, want, name) in [
            (c.a0, 0.011796, "a0"),
            (c.b1, 1.670117, "b1"),
            (c.b2, -0.717303, "b2"),
        ] {
            assert!(
                (got - want).abs() < COEFF_TOL,
                "CFC 180 {name}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn val_dc_and_corner_gains_match_the_exact_response() {
        for cfc in Cfc::ALL {
            let c = Coefficients::new(cfc, 1e-4);
            assert!((c.gain(0.0, 1e-4) - 1.0).abs() < 1e-12, "{cfc:?} DC gain");
            // One pass is a Butterworth pre-warped to be exactly −3 dB at
            // ωd/2π = 2.0775·CFC, so the forward–backward pair (the squared
            // gain) is exactly 1/2 there, and −3 dB near 5/3·CFC.
            let pair = |f: f64| c.gain(f, 1e-4).powi(2);
            let corner = pair(cfc.class() * 2.0775);
            assert!(
                (corner - 0.5).abs() < 1e-9,
                "{cfc:?}: pair gain at 2.0775·CFC = {corner}"
            );
            // Everywhere: the exact response of the bilinear-transformed
            // Butterworth, |H|² = 1/(1 + (tan(π f T)/ωa)⁴) per pass.
            let wa = (std::f64::consts::PI * cfc.class() * 2.0775 * 1e-4).tan();
            for f in [10.0, 100.0, 500.0, 1000.0, 1666.7, 3000.0, 4500.0] {
                let exact = 1.0 / (1.0 + ((std::f64::consts::PI * f * 1e-4).tan() / wa).powi(4));
                assert!(
                    (pair(f) - exact).abs() < 1e-9,
                    "{cfc:?} at {f} Hz: {} vs {exact}",
                    pair(f)
                );
            }
        }
        // and a constant signal passes unchanged
        let y = filter(Cfc::Cfc60, 1e-4, &[3.0; 500]);
        assert!(y.iter().all(|v| (v - 3.0).abs() < 1e-12));
    }

    #[test]
    fn val_a_sine_is_attenuated_by_the_squared_gain_without_phase_shift() {
        let (f, dt) = (1500.0, 1e-4);
        let x: Vec<f64> = (0..4000)
            .map(|k| (std::f64::consts::TAU * f * k as f64 * dt).sin())
            .collect();
        let y = filter(Cfc::Cfc1000, dt, &x);
        let g2 = Coefficients::new(Cfc::Cfc1000, dt).gain(f, dt).powi(2);
        // away from the ends the output is g²·x, in phase
        for k in 1000..3000 {
            assert!(
                (y[k] - g2 * x[k]).abs() < 1e-6,
                "sample {k}: {} vs {}",
                y[k],
                g2 * x[k]
            );
        }
    }
}
