//! A crash pulse: body 1's motion prescribed from the car's deceleration,
//! a standard shape or a measured table. a1(t) is given; v1 and x1 are its
//! exact integrals (closed forms for the sine shapes, piecewise polynomials
//! for the piecewise-linear ones), with x1(0) = 0 and v1(0) the initial
//! speed. After the pulse a1 = 0 and the car coasts.
//!
//! The times where a1 or one of its derivatives jumps are the pulse's
//! [`kinks`](Pulse::kinks): an integrator that must keep its order steps
//! onto them, never across.

pub use crate::scenario::PulseShape as Shape;
use std::f64::consts::PI;

/// One straight piece of a piecewise-linear a1, on [t0, t1].
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece {
    t0: f64,
    t1: f64,
    a0: f64,
    slope: f64,
    /// v1 − v1(0) and x1 − v1(0)·t at t0.
    dv0: f64,
    dx0: f64,
}

#[derive(Clone, Debug, PartialEq)]
enum Form {
    HalfSine { a: f64, t: f64 },
    Haversine { a: f64, t: f64 },
    Linear { pieces: Vec<Piece> },
}

/// Body 1's prescribed motion.
#[derive(Clone, Debug, PartialEq)]
pub struct Pulse {
    /// The pulse's shape, as the model evaluates it.
    pub shape: Shape,
    v0: f64,
    form: Form,
    /// The end of the pulse \[s\]: a1 = 0 after it.
    end_s: f64,
}

impl Pulse {
    /// The motion of a car at `v0_m_per_s` under `shape` (validated: peaks
    /// and durations > 0, a table with t₀ ≤ 0 and increasing times).
    pub fn new(shape: Shape, v0_m_per_s: f64) -> Pulse {
        let (form, end_s) = match &shape {
            Shape::HalfSine {
                peak_m_per_s2,
                duration_s,
            } => (
                Form::HalfSine {
                    a: *peak_m_per_s2,
                    t: *duration_s,
                },
                *duration_s,
            ),
            Shape::Haversine {
                peak_m_per_s2,
                duration_s,
            } => (
                Form::Haversine {
                    a: *peak_m_per_s2,
                    t: *duration_s,
                },
                *duration_s,
            ),
            Shape::Trapezoid {
                peak_m_per_s2,
                rise_s,
                plateau_s,
                fall_s,
            } => {
                let a = -peak_m_per_s2;
                let (t1, t2) = (*rise_s, rise_s + plateau_s);
                let t3 = t2 + fall_s;
                // rise, plateau, fall (a zero-length one is dropped: a step)
                let pieces = [
                    [(0.0, 0.0), (t1, a)],
                    [(t1, a), (t2, a)],
                    [(t2, a), (t3, 0.0)],
                ];
                (
                    Form::Linear {
                        pieces: integrate(&pieces),
                    },
                    t3,
                )
            }
            Shape::Table { samples } => {
                let mut pieces = Vec::new();
                for w in samples.windows(2) {
                    let [(ta, aa), (tb, ab)] = [w[0], w[1]];
                    if tb <= 0.0 {
                        continue;
                    }
                    // clip the piece that spans t = 0 to its part after 0
                    let (t0, a0) = if ta < 0.0 {
                        (0.0, aa + (ab - aa) * (0.0 - ta) / (tb - ta))
                    } else {
                        (ta, aa)
                    };
                    pieces.push([(t0, a0), (tb, ab)]);
                }
                let end = samples.last().map_or(0.0, |s| s.0.max(0.0));
                (
                    Form::Linear {
                        pieces: integrate(&pieces),
                    },
                    end,
                )
            }
        };
        Pulse {
            shape,
            v0: v0_m_per_s,
            form,
            end_s,
        }
    }

    /// The end of the pulse \[s\].
    pub fn end_s(&self) -> f64 {
        self.end_s
    }

    /// (a1, v1 − v0, x1 − v0·t) at `t` ≥ 0, before the coasting after the
    /// end is added.
    fn within(&self, t: f64) -> (f64, f64, f64) {
        let t = t.clamp(0.0, self.end_s);
        match &self.form {
            Form::HalfSine { a, t: d } => {
                let w = PI / d;
                (
                    -a * (w * t).sin(),
                    -a / w * (1.0 - (w * t).cos()),
                    -a / w * (t - (w * t).sin() / w),
                )
            }
            Form::Haversine { a, t: d } => {
                let w = 2.0 * PI / d;
                (
                    -0.5 * a * (1.0 - (w * t).cos()),
                    -0.5 * a * (t - (w * t).sin() / w),
                    -0.5 * a * (0.5 * t * t - (1.0 - (w * t).cos()) / (w * w)),
                )
            }
            Form::Linear { pieces } => {
                let i = pieces.partition_point(|p| p.t1 < t);
                let Some(p) = pieces.get(i.min(pieces.len().saturating_sub(1))) else {
                    return (0.0, 0.0, 0.0);
                };
                let s = (t - p.t0).max(0.0);
                (
                    p.a0 + p.slope * s,
                    p.dv0 + p.a0 * s + 0.5 * p.slope * s * s,
                    p.dx0 + p.dv0 * s + 0.5 * p.a0 * s * s + p.slope * s * s * s / 6.0,
                )
            }
        }
    }

    /// Body 1's acceleration at `t` \[m/s²\] (0 after the pulse).
    pub fn a1_m_per_s2(&self, t: f64) -> f64 {
        if t > self.end_s || t < 0.0 {
            0.0
        } else {
            self.within(t).0
        }
    }

    /// Body 1's acceleration at `t` on the stretch between kinks that
    /// begins at `segment_start` (a kink, or 0): at a jump of a1 the two
    /// sides are two pieces, and an integrator stepping from the jump must
    /// see the piece it steps into, where [`a1_m_per_s2`](Self::a1_m_per_s2)
    /// gives the one that ends there. Within a stretch the two agree.
    pub fn a1_in_segment(&self, t: f64, segment_start: f64) -> f64 {
        match &self.form {
            // continuous everywhere: no sides
            Form::HalfSine { .. } | Form::Haversine { .. } => self.a1_m_per_s2(t),
            Form::Linear { pieces } => {
                if t < 0.0 || segment_start >= self.end_s {
                    return 0.0;
                }
                // the first piece that ends after the stretch's start
                let i = pieces.partition_point(|p| p.t1 <= segment_start);
                match pieces.get(i) {
                    Some(p) => p.a0 + p.slope * (t - p.t0).max(0.0),
                    None => 0.0,
                }
            }
        }
    }

    /// Body 1's velocity at `t` \[m/s\].
    pub fn v1_m_per_s(&self, t: f64) -> f64 {
        self.v0 + self.within(t).1
    }

    /// Body 1's travel since t = 0 \[m\].
    pub fn x1_m(&self, t: f64) -> f64 {
        let (_, dv_end, dx_end) = self.within(self.end_s);
        if t > self.end_s {
            self.v0 * t + dx_end + dv_end * (t - self.end_s)
        } else {
            let (_, _, dx) = self.within(t);
            self.v0 * t + dx
        }
    }

    /// The speed the pulse takes off the car, v1(0) − v1(end) \[m/s\]:
    /// positive for a deceleration.
    pub fn delta_v_m_per_s(&self) -> f64 {
        -self.within(self.end_s).1
    }

    /// The largest deceleration over t ≥ 0, −min a1 \[m/s²\].
    pub fn peak_deceleration_m_per_s2(&self) -> f64 {
        match &self.form {
            Form::HalfSine { a, .. } | Form::Haversine { a, .. } => *a,
            Form::Linear { pieces } => pieces
                .iter()
                .flat_map(|p| [p.a0, p.a0 + p.slope * (p.t1 - p.t0)])
                .fold(0.0, |m, a| m.max(-a)),
        }
    }

    /// The times after 0 where a1 or a derivative jumps, in order: the
    /// shapes' ends and corners, every table sample.
    pub fn kinks(&self) -> Vec<f64> {
        let mut k: Vec<f64> = match &self.form {
            Form::HalfSine { t, .. } | Form::Haversine { t, .. } => vec![*t],
            Form::Linear { pieces } => pieces.iter().map(|p| p.t1).collect(),
        };
        k.retain(|t| *t > 0.0);
        k.dedup();
        k
    }
}

/// The pieces (pairs of (t, a) points, zero-length ones dropped) with v and
/// x integrated exactly up to each piece's start.
fn integrate(points: &[[(f64, f64); 2]]) -> Vec<Piece> {
    let mut pieces = Vec::new();
    let (mut dv, mut dx, mut t_last) = (0.0, 0.0, 0.0);
    for [(t0, a0), (t1, a1)] in points.iter().copied() {
        if t1 <= t0 {
            continue;
        }
        // coast between pieces (a table has none; a gap would be a1 = 0)
        dx += dv * (t0 - t_last);
        let slope = (a1 - a0) / (t1 - t0);
        pieces.push(Piece {
            t0,
            t1,
            a0,
            slope,
            dv0: dv,
            dx0: dx,
        });
        let s = t1 - t0;
        dx += dv * s + 0.5 * a0 * s * s + slope * s * s * s / 6.0;
        dv += a0 * s + 0.5 * slope * s * s;
        t_last = t1;
    }
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: f64 = 250.0;

    fn shapes() -> Vec<(Shape, f64)> {
        vec![
            (
                Shape::HalfSine {
                    peak_m_per_s2: A,
                    duration_s: 0.08,
                },
                2.0 * A * 0.08 / PI,
            ),
            (
                Shape::Haversine {
                    peak_m_per_s2: A,
                    duration_s: 0.08,
                },
                A * 0.08 / 2.0,
            ),
            (
                Shape::Trapezoid {
                    peak_m_per_s2: A,
                    rise_s: 0.01,
                    plateau_s: 0.05,
                    fall_s: 0.02,
                },
                A * (0.05 + (0.01 + 0.02) / 2.0),
            ),
            (
                Shape::Trapezoid {
                    peak_m_per_s2: A,
                    rise_s: 0.0,
                    plateau_s: 0.05,
                    fall_s: 0.0,
                },
                A * 0.05,
            ),
        ]
    }

    #[test]
    fn val_delta_v_of_each_shape_is_its_closed_form() {
        for (shape, dv) in shapes() {
            let p = Pulse::new(shape.clone(), 15.0);
            let got = p.delta_v_m_per_s();
            assert!((got - dv).abs() <= 1e-12 * dv, "{shape:?}: {got} vs {dv}");
            assert!((15.0 - p.v1_m_per_s(1.0) - dv).abs() <= 1e-12 * dv);
        }
    }

    /// v1 is the integral of a1, and x1 of v1: checked by fine Simpson
    /// quadrature between the kinks, for every shape.
    #[test]
    fn val_velocity_and_travel_integrate_the_acceleration() {
        for (shape, _) in shapes() {
            let p = Pulse::new(shape.clone(), 15.0);
            let mut bounds = vec![0.0];
            bounds.extend(p.kinks());
            bounds.push(0.12);
            let (mut v, mut x) = (15.0, 0.0);
            for w in bounds.windows(2) {
                let n = 2000;
                let h = (w[1] - w[0]) / n as f64;
                for i in 0..n {
                    let t0 = w[0] + i as f64 * h;
                    let (a0, am, a1) = (
                        p.a1_m_per_s2(t0 + 1e-15),
                        p.a1_m_per_s2(t0 + 0.5 * h),
                        p.a1_m_per_s2(t0 + h - 1e-15),
                    );
                    let (v0, vm, v1) = (
                        p.v1_m_per_s(t0),
                        p.v1_m_per_s(t0 + 0.5 * h),
                        p.v1_m_per_s(t0 + h),
                    );
                    v += h / 6.0 * (a0 + 4.0 * am + a1);
                    x += h / 6.0 * (v0 + 4.0 * vm + v1);
                }
                let t = w[1];
                assert!((v - p.v1_m_per_s(t)).abs() < 1e-9, "{shape:?} v at {t}");
                assert!((x - p.x1_m(t)).abs() < 1e-9, "{shape:?} x at {t}");
            }
        }
    }

    #[test]
    fn a_table_is_linear_between_samples_and_zero_after() {
        let p = Pulse::new(
            Shape::Table {
                samples: vec![(-0.01, 0.0), (0.0, -100.0), (0.02, -300.0), (0.04, 0.0)],
            },
            10.0,
        );
        assert_eq!(p.a1_m_per_s2(0.01), -200.0);
        assert_eq!(p.a1_m_per_s2(0.05), 0.0);
        assert_eq!(p.kinks(), vec![0.02, 0.04]);
        // ΔV: the trapezoid rule is exact for linear pieces
        let dv = 0.02 * (100.0 + 300.0) / 2.0 + 0.02 * 300.0 / 2.0;
        assert!((p.delta_v_m_per_s() - dv).abs() < 1e-12);
        assert_eq!(p.peak_deceleration_m_per_s2(), 300.0);
        assert_eq!(p.x1_m(0.0), 0.0);
    }

    #[test]
    fn a_table_starting_before_zero_is_cut_at_zero() {
        let p = Pulse::new(
            Shape::Table {
                samples: vec![(-0.01, -50.0), (0.01, -150.0)],
            },
            10.0,
        );
        assert!((p.a1_m_per_s2(0.0) + 100.0).abs() < 1e-12);
        assert!((p.delta_v_m_per_s() - 0.01 * 125.0).abs() < 1e-12);
    }
}
