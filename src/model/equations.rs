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

    /// The mass matrix A(q) and the generalized forces F(q, q̇).
    pub fn mass_matrix_and_forces(&self, s: &State) -> (Matrix3<f64>, Vector3<f64>) {
        let c = self.constants();
        let (sin2, cos2) = s.theta2_rad.sin_cos();
        let (sin3, cos3) = s.theta3_rad.sin_cos();
        // cos(θ2−θ3) and sin(θ3−θ2) from the same four values: no more trig.
        let cos23 = cos2 * cos3 + sin2 * sin3;
        let sin32 = sin3 * cos2 - cos3 * sin2;
        let (w2, w3) = (s.omega2_rad_per_s, s.omega3_rad_per_s);
        let g = self.gravity_m_per_s2;
        let neck = self.neck_stiffness_n_m_per_rad * (s.theta3_rad - s.theta2_rad);

        let a12 = c.b2 * cos2;
        let a13 = c.b3 * cos3;
        let a23 = c.c * cos23;
        #[rustfmt::skip]
        let a = Matrix3::new(
            c.total_mass, a12,  a13,
            a12,          c.i2, a23,
            a13,          a23,  c.i3,
        );
        let f = Vector3::new(
            c.b2 * w2 * w2 * sin2 + c.b3 * w3 * w3 * sin3 + self.base.force_n(s.x1_m),
            c.c * w3 * w3 * sin32 + c.b2 * g * sin2 - self.hip_stiffness_n_m_per_rad * s.theta2_rad
                + neck,
            -c.c * w2 * w2 * sin32 + c.b3 * g * sin3 - neck,
        );
        (a, f)
    }

    /// q̈ from the equations of motion at a state.
    pub fn accelerations(&self, s: &State) -> Accelerations {
        let (a, f) = self.mass_matrix_and_forces(s);
        let q_dd = a
            .cholesky()
            .map(|chol| chol.solve(&f))
            // A is SPD for every finite q; only a non-finite state lands here,
            // and the solver reports that state as non-finite.
            .unwrap_or_else(|| Vector3::repeat(f64::NAN));
        Accelerations {
            a1_m_per_s2: q_dd[0],
            eps2_rad_per_s2: q_dd[1],
            eps3_rad_per_s2: q_dd[2],
        }
    }
}
