//! The paper's equations of motion, A(q)·q̈ = F(q, q̇) (eqs. 18–23), with the
//! rod inertias J = m·l²/12. The mass matrix is symmetric positive definite
//! for every q, so the 3×3 system is solved by Cholesky.

use super::{Accelerations, Model, State};
use nalgebra::{Matrix3, Vector3};

/// The configuration-independent coefficients of A(q) and F(q, q̇).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Constants {
    /// M = m1 + m2 + m3
    pub total_mass: f64,
    /// B2 = m2·l2/2 + m3·l2
    pub b2: f64,
    /// B3 = m3·l3/2
    pub b3: f64,
    /// C = m3·l2·l3/2
    pub c: f64,
    /// I2 = m2·l2²/3 + m3·l2² (J2 + m2·(l2/2)² + m3·l2²)
    pub i2: f64,
    /// I3 = m3·l3²/3 (J3 + m3·(l3/2)²)
    pub i3: f64,
}

/// The sines and cosines of one configuration: two `sin_cos` calls, and the
/// angle differences by the addition formulas.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Trig {
    pub sin2: f64,
    pub cos2: f64,
    pub sin3: f64,
    pub cos3: f64,
}

impl Trig {
    #[inline]
    pub fn of(s: &State) -> Trig {
        let (sin2, cos2) = s.theta2_rad.sin_cos();
        let (sin3, cos3) = s.theta3_rad.sin_cos();
        Trig {
            sin2,
            cos2,
            sin3,
            cos3,
        }
    }

    /// cos(θ2 − θ3)
    #[inline]
    pub fn cos23(&self) -> f64 {
        self.cos2 * self.cos3 + self.sin2 * self.sin3
    }

    /// sin(θ3 − θ2)
    #[inline]
    pub fn sin32(&self) -> f64 {
        self.sin3 * self.cos2 - self.cos3 * self.sin2
    }
}

/// The model's equations with every configuration-independent coefficient
/// computed once: what a solver evaluates millions of times.
#[derive(Clone, Debug)]
pub struct Dynamics {
    c: Constants,
    base: super::BaseMotion,
    k12: f64,
    k23: f64,
    /// The dampers (c01, c12, c23), when any is on: the paper's undamped
    /// model takes no extra operation.
    damping: Option<[f64; 3]>,
    g: f64,
}

impl Model {
    pub(crate) fn constants(&self) -> Constants {
        let (m2, l2) = (self.torso.mass_kg, self.torso.length_m);
        let m3 = self.head.mass_kg;
        let d2 = self.torso.cg_from_joint_m();
        let d3 = self.head.cg_from_joint_m();
        Constants {
            total_mass: self.body1_mass_kg + m2 + m3,
            b2: m2 * d2 + m3 * l2,
            b3: m3 * d3,
            c: m3 * l2 * d3,
            i2: self.torso.inertia_cg_kg_m2() + m2 * d2 * d2 + m3 * l2 * l2,
            i3: self.head.inertia_cg_kg_m2() + m3 * d3 * d3,
        }
    }

    /// The equations of motion, ready to evaluate.
    pub fn dynamics(&self) -> Dynamics {
        Dynamics {
            c: self.constants(),
            base: self.base.clone(),
            k12: self.hip_stiffness_n_m_per_rad,
            k23: self.neck_stiffness_n_m_per_rad,
            damping: self.is_damped().then_some([
                self.front_damping_n_s_per_m,
                self.hip_damping_n_m_s_per_rad,
                self.neck_damping_n_m_s_per_rad,
            ]),
            g: self.gravity_m_per_s2,
        }
    }

    /// q̈ from the equations of motion at a state.
    pub fn accelerations(&self, s: &State) -> Accelerations {
        self.dynamics().accelerations(s)
    }
}

impl Dynamics {
    /// The mass matrix A(q) and the generalized forces F(q, q̇).
    #[inline]
    pub fn mass_matrix_and_forces(&self, s: &State) -> (Matrix3<f64>, Vector3<f64>) {
        self.mass_matrix_and_forces_with(s, &Trig::of(s))
    }

    /// [`mass_matrix_and_forces`](Self::mass_matrix_and_forces) from the
    /// state's sines and cosines, already computed.
    #[inline]
    fn mass_matrix_and_forces_with(&self, s: &State, trig: &Trig) -> (Matrix3<f64>, Vector3<f64>) {
        let c = &self.c;
        let (sin2, cos2, sin3, cos3) = (trig.sin2, trig.cos2, trig.sin3, trig.cos3);
        let (cos23, sin32) = (trig.cos23(), trig.sin32());
        let (w2, w3) = (s.omega2_rad_per_s, s.omega3_rad_per_s);
        let neck = self.k23 * (s.theta3_rad - s.theta2_rad);

        let a12 = c.b2 * cos2;
        let a13 = c.b3 * cos3;
        let a23 = c.c * cos23;
        #[rustfmt::skip]
        let a = Matrix3::new(
            c.total_mass, a12,  a13,
            a12,          c.i2, a23,
            a13,          a23,  c.i3,
        );
        let mut f = Vector3::new(
            c.b2 * w2 * w2 * sin2 + c.b3 * w3 * w3 * sin3 + self.base.force_n(s.x1_m),
            c.c * w3 * w3 * sin32 + c.b2 * self.g * sin2 - self.k12 * s.theta2_rad + neck,
            -c.c * w2 * w2 * sin32 + c.b3 * self.g * sin3 - neck,
        );
        if let Some([c01, c12, c23]) = self.damping {
            // −∂R/∂q̇ of Rayleigh's R = ½c01·v1² + ½c12·ω2² + ½c23·(ω3 − ω2)²:
            // each damper opposes its joint's relative rate, as the springs
            // beside them oppose the relative angle
            let neck_rate = c23 * (w3 - w2);
            f += Vector3::new(-c01 * s.v1_m_per_s, -c12 * w2 + neck_rate, -neck_rate);
        }
        (a, f)
    }

    /// q̈ from the equations of motion at a state.
    #[inline]
    pub fn accelerations(&self, s: &State) -> Accelerations {
        self.accelerations_with(s, [0.0; 3])
    }

    /// q̈ with extra generalized forces `q_extra` on (x1, θ2, θ3) (contact).
    /// q̈ at time `t` with extra generalized forces: under a pulse, a1 is
    /// the pulse's and θ̈ solve rows 2 and 3 of A(q)·q̈ = F + Q with ẍ1
    /// given; otherwise the whole 3×3 system, as [`accelerations_with`].
    ///
    /// [`accelerations_with`]: Self::accelerations_with
    #[inline]
    pub fn accelerations_at(&self, t: f64, s: &State, q_extra: [f64; 3]) -> Accelerations {
        let a1 = self.base.pulse().map(|p| p.a1_m_per_s2(t));
        self.accelerations_given(a1, s, q_extra, &Trig::of(s))
    }

    /// [`accelerations_at`](Self::accelerations_at) on the stretch between
    /// the pulse's kinks that begins at `segment_start`: at a jump of a1,
    /// the side the stretch lies on (see [`super::Pulse::a1_in_segment`]).
    #[inline]
    pub fn accelerations_in_segment(
        &self,
        t: f64,
        segment_start: f64,
        s: &State,
        q_extra: [f64; 3],
    ) -> Accelerations {
        self.accelerations_in_segment_with(t, segment_start, s, q_extra, &Trig::of(s))
    }

    /// [`accelerations_in_segment`](Self::accelerations_in_segment) from
    /// the state's sines and cosines, already computed.
    #[inline]
    pub(crate) fn accelerations_in_segment_with(
        &self,
        t: f64,
        segment_start: f64,
        s: &State,
        q_extra: [f64; 3],
        trig: &Trig,
    ) -> Accelerations {
        let a1 = self.base.pulse().map(|p| p.a1_in_segment(t, segment_start));
        self.accelerations_given(a1, s, q_extra, trig)
    }

    #[inline]
    fn accelerations_given(
        &self,
        a1: Option<f64>,
        s: &State,
        q_extra: [f64; 3],
        trig: &Trig,
    ) -> Accelerations {
        let Some(a1) = a1 else {
            return self.solve(self.mass_matrix_and_forces_with(s, trig), q_extra);
        };
        let (a, f) = self.mass_matrix_and_forces_with(s, trig);
        let r2 = f[1] + q_extra[1] - a[(1, 0)] * a1;
        let r3 = f[2] + q_extra[2] - a[(2, 0)] * a1;
        // the lower 2×2 block of an SPD matrix is SPD: its determinant is > 0
        let det = a[(1, 1)] * a[(2, 2)] - a[(1, 2)] * a[(2, 1)];
        Accelerations {
            a1_m_per_s2: a1,
            eps2_rad_per_s2: (a[(2, 2)] * r2 - a[(1, 2)] * r3) / det,
            eps3_rad_per_s2: (a[(1, 1)] * r3 - a[(2, 1)] * r2) / det,
        }
    }

    /// The x-force the prescribed motion exerts on the occupant through body
    /// 1 (hip and panel together): the rate of the occupant's momentum along
    /// x, λ = M·a1 + d²/dt²(B2·sin θ2 + B3·sin θ3). Its power λ·v1 is what
    /// the pulse feeds into the occupant's energy.
    pub fn prescribed_force_n(&self, s: &State, a: &Accelerations) -> f64 {
        self.prescribed_force_with(s, a, &Trig::of(s))
    }

    /// [`prescribed_force_n`](Self::prescribed_force_n) from the state's
    /// sines and cosines, already computed.
    #[inline]
    pub(crate) fn prescribed_force_with(&self, s: &State, a: &Accelerations, trig: &Trig) -> f64 {
        let c = &self.c;
        let (sin2, cos2, sin3, cos3) = (trig.sin2, trig.cos2, trig.sin3, trig.cos3);
        let (w2, w3) = (s.omega2_rad_per_s, s.omega3_rad_per_s);
        c.total_mass * a.a1_m_per_s2
            + c.b2 * (cos2 * a.eps2_rad_per_s2 - sin2 * w2 * w2)
            + c.b3 * (cos3 * a.eps3_rad_per_s2 - sin3 * w3 * w3)
    }

    /// The occupant's momentum along x, M·v1 + B2·cos θ2·ω2 + B3·cos θ3·ω3
    /// (with M the occupant's mass under a pulse).
    pub fn momentum_x(&self, s: &State) -> f64 {
        let c = &self.c;
        c.total_mass * s.v1_m_per_s
            + c.b2 * s.theta2_rad.cos() * s.omega2_rad_per_s
            + c.b3 * s.theta3_rad.cos() * s.omega3_rad_per_s
    }

    /// The accelerations at state `s` with the generalized forces `q_extra` added
    /// to the right-hand side F (on x1 \[N\], θ2 and θ3 \[N·m\]), e.g. a contact's.
    #[inline]
    pub fn accelerations_with(&self, s: &State, q_extra: [f64; 3]) -> Accelerations {
        self.solve(self.mass_matrix_and_forces(s), q_extra)
    }

    /// A(q)·q̈ = F + Q solved for q̈.
    #[inline]
    fn solve(&self, (a, mut f): (Matrix3<f64>, Vector3<f64>), q_extra: [f64; 3]) -> Accelerations {
        f += Vector3::from(q_extra);
        // A is SPD for every finite q, with a condition number near 1e4 for
        // human proportions. nalgebra's closed-form 3×3 inverse (cofactors,
        // one division) measured 1.8× faster here than its Cholesky, whose
        // generic loop is not inlined and sits on the RK4 stages' critical
        // path (219 vs 385 µs per paper run); both are backward stable enough
        // at this conditioning (≈1e-12 relative). The inverse is symmetric,
        // so `solve_symmetric` computes six of its cofactors, not nine, by
        // nalgebra's own operations: the same bits. Only a non-finite state
        // makes A singular, and the solver then reports it as non-finite.
        let q_dd = solve_symmetric(&a, &f);
        Accelerations {
            a1_m_per_s2: q_dd[0],
            eps2_rad_per_s2: q_dd[1],
            eps3_rad_per_s2: q_dd[2],
        }
    }
}

/// A⁻¹·f for a symmetric 3×3 A, the same bits as nalgebra's
/// `a.try_inverse().map(|inv| inv * f)` (NaN where that finds A singular):
/// its cofactor formulas, each product and difference in its order, but
/// the three below the diagonal taken from above it (for a symmetric A
/// they are the same numbers: x − y = −(y − x) exactly), then the product
/// summed column by column as nalgebra's gemv does. Only the upper
/// triangle of `a` is read.
#[inline]
pub(crate) fn solve_symmetric(a: &Matrix3<f64>, f: &Vector3<f64>) -> Vector3<f64> {
    let (m11, m12, m13) = (a[(0, 0)], a[(0, 1)], a[(0, 2)]);
    let (m22, m23, m33) = (a[(1, 1)], a[(1, 2)], a[(2, 2)]);
    let minor_m12_m23 = m22 * m33 - m23 * m23;
    let minor_m11_m23 = m12 * m33 - m13 * m23;
    let minor_m11_m22 = m12 * m23 - m13 * m22;
    let det = m11 * minor_m12_m23 - m12 * minor_m11_m23 + m13 * minor_m11_m22;
    if det == 0.0 {
        return Vector3::repeat(f64::NAN);
    }
    let i11 = minor_m12_m23 / det;
    let i12 = -minor_m11_m23 / det;
    let i13 = minor_m11_m22 / det;
    let i22 = (m11 * m33 - m13 * m13) / det;
    let i23 = (m13 * m12 - m23 * m11) / det;
    let i33 = (m11 * m22 - m12 * m12) / det;
    Vector3::new(
        i11 * f[0] + i12 * f[1] + i13 * f[2],
        i12 * f[0] + i22 * f[1] + i23 * f[2],
        i13 * f[0] + i23 * f[1] + i33 * f[2],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The symmetric solve gives nalgebra's inverse-and-multiply to the
    /// bit, on the model's own mass matrices (random states of random
    /// occupants) and on random symmetric matrices from well conditioned
    /// to near singular.
    #[test]
    fn the_symmetric_solve_is_nalgebras_to_the_bit() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let reference = |a: &Matrix3<f64>, f: &Vector3<f64>| {
            a.try_inverse()
                .map(|inv| inv * f)
                .unwrap_or_else(|| Vector3::repeat(f64::NAN))
        };
        let same = |a: &Matrix3<f64>, f: &Vector3<f64>| {
            let (ours, theirs) = (solve_symmetric(a, f), reference(a, f));
            for i in 0..3 {
                if ours[i].is_nan() && theirs[i].is_nan() {
                    continue;
                }
                assert_eq!(
                    ours[i].to_bits(),
                    theirs[i].to_bits(),
                    "{a} {f}: {ours} vs {theirs}"
                );
            }
        };
        let mut model = crate::Model::from_scenario(&crate::scenario::Scenario::built_in());
        for _ in 0..2000 {
            model.torso.mass_kg = 1.0 + 100.0 * next();
            model.head.mass_kg = 0.5 + 10.0 * next();
            model.torso.length_m = 0.1 + next();
            model.head.length_m = 0.05 + 0.5 * next();
            let s = State {
                x1_m: next() - 0.5,
                theta2_rad: 20.0 * (next() - 0.5),
                theta3_rad: 20.0 * (next() - 0.5),
                v1_m_per_s: 30.0 * (next() - 0.5),
                omega2_rad_per_s: 100.0 * (next() - 0.5),
                omega3_rad_per_s: 100.0 * (next() - 0.5),
            };
            let (a, f) = model.dynamics().mass_matrix_and_forces(&s);
            same(&a, &f);
        }
        for k in 0..2000 {
            // A = Qᵀ·diag(λ)·Q-like: eigenvalues spread over up to 16
            // decades, so the condition runs from 1 to 1e16
            let spread = 10f64.powf(16.0 * (k as f64 / 2000.0));
            let v: Vec<f64> = (0..6).map(|_| next() - 0.5).collect();
            let b = Matrix3::new(v[0], v[1], v[2], v[3], v[4], v[5], v[1], v[5], v[0]);
            let d = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0 / spread.sqrt(), 1.0 / spread));
            let a = b.transpose() * d * b;
            let a = (a + a.transpose()) * 0.5; // exactly symmetric
            let f = Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5);
            same(&a, &f);
        }
        // singular and non-finite
        same(&Matrix3::from_element(1.0), &Vector3::new(1.0, 2.0, 3.0));
        same(
            &Matrix3::from_element(f64::NAN),
            &Vector3::new(1.0, 2.0, 3.0),
        );
    }
}
