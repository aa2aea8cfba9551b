//! The one description of the occupant model that both solvers are built
//! from: masses, inertias, lengths, springs, gravity and the initial state,
//! plus the paper's equations of motion (eqs. 18–23) and the derived
//! quantities (energy, eq. 25).
//!
//! Conventions (see `../shared/notes/model.md`): x forward, y up, gravity −y;
//! angles from the vertical, positive when the top of the segment moves
//! forward (+x). The hip joint sits at body 1's CG; body 1 only translates.

pub mod contact;
mod equations;
pub mod pulse;

pub use crate::history::{Accelerations, State};
pub use equations::Dynamics;
pub use pulse::Pulse;

use crate::history::Sample;
use crate::scenario::{Scenario, VehicleMotion};
use contact::law::{ContactLaw, response_by_rate};
use contact::{ContactGeometry, Head, Panel};
pub(crate) use equations::Trig;

/// How body 1 (car + legs + pelvis) moves: the paper's elastic front
/// structure, or a prescribed crash pulse.
#[derive(Clone, Debug, PartialEq)]
pub enum BaseMotion {
    /// Body 1 is a free mass on a linear spring to the barrier:
    /// force −k01·x1, potential k01·x1²/2.
    Spring {
        /// k01, the front structure's stiffness \[N/m\].
        stiffness_n_per_m: f64,
    },
    /// Body 1's motion is prescribed: x1, v1 and a1 are the pulse's, and
    /// the model is the two angle equations driven by a1(t). Body 1's mass
    /// plays no part (the model's `body1_mass_kg` is 0), so T + V is the
    /// occupant's (bodies 2 and 3) in the ground frame, and it changes by
    /// the work the prescribed motion does on the occupant.
    Pulse(Pulse),
}

impl BaseMotion {
    /// Force of the front structure on body 1 along x (none under a pulse).
    pub fn force_n(&self, x1_m: f64) -> f64 {
        match self {
            BaseMotion::Spring { stiffness_n_per_m } => -stiffness_n_per_m * x1_m,
            BaseMotion::Pulse(_) => 0.0,
        }
    }

    /// Potential energy stored in the front structure.
    pub fn potential_j(&self, x1_m: f64) -> f64 {
        match self {
            BaseMotion::Spring { stiffness_n_per_m } => 0.5 * stiffness_n_per_m * x1_m * x1_m,
            BaseMotion::Pulse(_) => 0.0,
        }
    }

    /// The front structure's stiffness, when body 1 is free.
    pub fn spring_stiffness_n_per_m(&self) -> Option<f64> {
        match self {
            BaseMotion::Spring { stiffness_n_per_m } => Some(*stiffness_n_per_m),
            BaseMotion::Pulse(_) => None,
        }
    }

    /// The pulse, when body 1's motion is prescribed.
    pub fn pulse(&self) -> Option<&Pulse> {
        match self {
            BaseMotion::Spring { .. } => None,
            BaseMotion::Pulse(p) => Some(p),
        }
    }
}

/// A uniform rod hinged at its lower end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// The rod's mass \[kg\].
    pub mass_kg: f64,
    /// The rod's length, joint to joint \[m\].
    pub length_m: f64,
}

impl Segment {
    /// Moment of inertia about the CG of a uniform rod, J = m·l²/12 (the
    /// paper's choice, although its text speaks of point masses).
    pub fn inertia_cg_kg_m2(&self) -> f64 {
        self.mass_kg * self.length_m * self.length_m / 12.0
    }

    /// Distance from the lower joint to the CG.
    pub fn cg_from_joint_m(&self) -> f64 {
        0.5 * self.length_m
    }
}

/// The occupant model: everything a solver needs, in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Mass of body 1: car, legs and pelvis.
    pub body1_mass_kg: f64,
    /// How body 1 moves: on the front structure's spring, or prescribed by a pulse.
    pub base: BaseMotion,
    /// Body 2: abdomen, thorax and arms.
    pub torso: Segment,
    /// Body 3: neck and head.
    pub head: Segment,
    /// k12, on θ2 (body 1 does not rotate).
    pub hip_stiffness_n_m_per_rad: f64,
    /// k23, on the relative angle θ3 − θ2.
    pub neck_stiffness_n_m_per_rad: f64,
    /// c01, the front structure's damper on v1 \[N·s/m\] (0 under a pulse).
    pub front_damping_n_s_per_m: f64,
    /// c12, the hip's damper on ω2 \[N·m·s/rad\].
    pub hip_damping_n_m_s_per_rad: f64,
    /// c23, the neck's damper on ω3 − ω2 \[N·m·s/rad\].
    pub neck_damping_n_m_s_per_rad: f64,
    /// Magnitude of gravity, acting along −y.
    pub gravity_m_per_s2: f64,
    /// State at t = 0.
    pub initial: State,
    /// The head circle and the panels fixed to body 1, when the scenario has
    /// panels.
    pub contact: Option<ContactGeometry>,
    /// The compliant law acting while the head penetrates a panel; `None`:
    /// contact is detected but exerts no force.
    pub contact_law: Option<ContactLaw>,
    /// The head CG's x relative to the hip at t = 0 \[m\], l2·sin θ2(0) +
    /// (l3/2)·sin θ3(0): where the head excursion is measured from (derived
    /// from `initial` by [`Model::from_scenario`]).
    pub head_cg_x0_rel_m: f64,
}

/// The construction of a history's sample lives with the model, which
/// derives its channels (the sample itself is data, in `crate::history`).
impl Sample {
    /// A sample from a state and its accelerations (which each solver obtains
    /// its own way); the derived channels use the one model's formulas.
    pub fn new(model: &Model, t_s: f64, state: State, accelerations: Accelerations) -> Sample {
        Sample::new_with_trig(model, t_s, state, accelerations, &Trig::of(&state))
    }

    /// [`Sample::new`] from the state's sines and cosines, which the solver
    /// has already computed for the accelerations (the same numbers, two
    /// `sin_cos` fewer).
    pub(crate) fn new_with_trig(
        model: &Model,
        t_s: f64,
        state: State,
        accelerations: Accelerations,
        trig: &Trig,
    ) -> Sample {
        let derived = model.derived_with(&state, trig);
        let (l2, l3) = (model.torso.length_m, model.head.length_m);
        let head_cg = model.point_acceleration_with(&state, &accelerations, trig, l2, 0.5 * l3);
        let m3 = model.head.mass_kg;
        let f = derived.contact_force_vec_n;
        let rel = state.theta3_rad - state.theta2_rad;
        let rel_rate = state.omega3_rad_per_s - state.omega2_rad_per_s;
        // Newton on body 3: m3·a_G3 = F_neck + m3·(0, −g) + F_contact
        let neck_force_n = [
            m3 * head_cg[0] - f[0],
            m3 * head_cg[1] + m3 * model.gravity_m_per_s2 - f[1],
        ];
        Sample {
            t_s,
            state,
            accelerations,
            v_cg3_rel_m_per_s: derived.v_cg3_rel_m_per_s,
            energy_j: derived.energy_j,
            head_accel_m_per_s2: model.point_acceleration_with(
                &state,
                &accelerations,
                trig,
                l2,
                model.head_center_from_neck_m(),
            ),
            penetration_m: derived.penetration_m,
            contact_force_n: derived.contact_force_n,
            chest_accel_m_per_s2: model.point_acceleration_with(
                &state,
                &accelerations,
                trig,
                0.5 * l2,
                0.0,
            ),
            neck_force_n,
            neck_axial_shear_n: crate::history::neck_axial_shear_n(
                neck_force_n,
                trig.sin3,
                trig.cos3,
            ),
            neck_moment_n_m: model.neck_stiffness_n_m_per_rad * rel
                + model.neck_damping_n_m_s_per_rad * rel_rate,
            head_excursion_x_m: l2 * trig.sin2 + 0.5 * l3 * trig.sin3 - model.head_cg_x0_rel_m,
            pulse_work_j: 0.0,
            damped_j: 0.0,
        }
    }
}

impl Model {
    /// The model a scenario describes.
    pub fn from_scenario(s: &Scenario) -> Model {
        let (body1_mass_kg, base) = match &s.vehicle.motion {
            VehicleMotion::FrontStructure {
                mass_kg,
                front_stiffness_n_per_m,
            } => (
                *mass_kg,
                BaseMotion::Spring {
                    stiffness_n_per_m: *front_stiffness_n_per_m,
                },
            ),
            VehicleMotion::Pulse(shape) => (
                0.0,
                BaseMotion::Pulse(Pulse::new(shape.clone(), s.vehicle.speed_m_per_s)),
            ),
        };
        Model {
            body1_mass_kg,
            base,
            torso: Segment {
                mass_kg: s.occupant.torso_mass_kg,
                length_m: s.occupant.torso_length_m,
            },
            head: Segment {
                mass_kg: s.occupant.head_mass_kg,
                length_m: s.occupant.head_length_m,
            },
            hip_stiffness_n_m_per_rad: s.occupant.hip_stiffness_n_m_per_rad,
            neck_stiffness_n_m_per_rad: s.occupant.neck_stiffness_n_m_per_rad,
            front_damping_n_s_per_m: s.vehicle.front_damping_n_s_per_m,
            hip_damping_n_m_s_per_rad: s.occupant.hip_damping_n_m_s_per_rad,
            neck_damping_n_m_s_per_rad: s.occupant.neck_damping_n_m_s_per_rad,
            gravity_m_per_s2: s.gravity_m_per_s2,
            initial: State {
                x1_m: s.initial.x1_m,
                theta2_rad: s.initial.theta2_rad,
                theta3_rad: s.initial.theta3_rad,
                v1_m_per_s: s.vehicle.speed_m_per_s,
                omega2_rad_per_s: s.initial.omega2_rad_per_s,
                omega3_rad_per_s: s.initial.omega3_rad_per_s,
            },
            contact: s
                .head
                .as_ref()
                .filter(|_| !s.panels.is_empty())
                .map(|h| ContactGeometry {
                    head: Head {
                        radius_m: h.radius_m,
                        center_from_neck_m: h.center_from_neck_m,
                    },
                    panels: s
                        .panels
                        .iter()
                        .map(|p| {
                            Panel::new(&p.name, &p.points_m).expect("validated with the scenario")
                        })
                        .collect(),
                }),
            contact_law: s.contact,
            head_cg_x0_rel_m: s.occupant.torso_length_m * s.initial.theta2_rad.sin()
                + 0.5 * s.occupant.head_length_m * s.initial.theta3_rad.sin(),
        }
    }

    /// Where the head's centre sits along body 3 (its CG when no `[head]`).
    pub fn head_center_from_neck_m(&self) -> f64 {
        self.contact
            .as_ref()
            .map_or(self.head.cg_from_joint_m(), |c| c.head.center_from_neck_m)
    }

    /// The head centre relative to the hip.
    pub fn head_center_rel_m(&self, s: &State) -> [f64; 2] {
        self.head_point_rel_m(s, self.head_center_from_neck_m())
    }

    /// [`head_center_rel_m`](Self::head_center_rel_m) from the state's sines
    /// and cosines (the same operations, so the same numbers).
    fn head_center_rel_with(&self, trig: &Trig) -> [f64; 2] {
        let (l2, d) = (self.torso.length_m, self.head_center_from_neck_m());
        [
            l2 * trig.sin2 + d * trig.sin3,
            l2 * trig.cos2 + d * trig.cos3,
        ]
    }

    /// The head centre's velocity relative to body 1.
    pub fn head_center_velocity_rel_m_per_s(&self, s: &State) -> [f64; 2] {
        self.head_point_velocity_rel_m_per_s(s, self.head_center_from_neck_m())
    }

    /// Position of the neck joint (top of body 2) relative to the hip.
    pub fn neck_rel_m(&self, s: &State) -> [f64; 2] {
        let (sin2, cos2) = s.theta2_rad.sin_cos();
        [self.torso.length_m * sin2, self.torso.length_m * cos2]
    }

    /// Position of a point at `distance_m` along body 3 from the neck joint,
    /// relative to the hip (body 1's frame, axes parallel to the world's).
    pub fn head_point_rel_m(&self, s: &State, distance_m: f64) -> [f64; 2] {
        let [nx, ny] = self.neck_rel_m(s);
        let (sin3, cos3) = s.theta3_rad.sin_cos();
        [nx + distance_m * sin3, ny + distance_m * cos3]
    }

    /// Velocity of that point relative to body 1.
    pub fn head_point_velocity_rel_m_per_s(&self, s: &State, distance_m: f64) -> [f64; 2] {
        let (sin2, cos2) = s.theta2_rad.sin_cos();
        let (sin3, cos3) = s.theta3_rad.sin_cos();
        let w2 = s.omega2_rad_per_s * self.torso.length_m;
        let w3 = s.omega3_rad_per_s * distance_m;
        [w2 * cos2 + w3 * cos3, -(w2 * sin2 + w3 * sin3)]
    }

    /// Speed of CG3 relative to body 1's frame, the paper's eq. 25 (with the
    /// lengths l2, l3 where the paper misprints I2, I3).
    pub fn v_cg3_rel_m_per_s(&self, s: &State) -> f64 {
        self.derived(s).v_cg3_rel_m_per_s
    }

    /// Whether any of the dampers c01, c12, c23 is on.
    pub fn is_damped(&self) -> bool {
        self.front_damping_n_s_per_m > 0.0
            || self.hip_damping_n_m_s_per_rad > 0.0
            || self.neck_damping_n_m_s_per_rad > 0.0
    }

    /// The power the dampers dissipate at a state, c01·v1² + c12·ω2² +
    /// c23·(ω3 − ω2)² ≥ 0 \[W\] (Rayleigh's dissipation function, twice):
    /// what the energy balance E + D adds up, D = ∫ this dt.
    pub fn damping_power_w(&self, s: &State) -> f64 {
        let rel = s.omega3_rad_per_s - s.omega2_rad_per_s;
        self.front_damping_n_s_per_m * s.v1_m_per_s * s.v1_m_per_s
            + self.hip_damping_n_m_s_per_rad * s.omega2_rad_per_s * s.omega2_rad_per_s
            + self.neck_damping_n_m_s_per_rad * rel * rel
    }

    /// Total energy T + V (paper eqs. 6 and 7), gravity's zero at the hip.
    pub fn energy_j(&self, s: &State) -> f64 {
        self.derived(s).energy_j
    }

    /// The size of the energy at a state: T plus the size of each potential
    /// term (front structure, hip, neck, gravity), so that terms of opposite
    /// sign cannot make it vanish. What energy errors are judged against.
    pub fn energy_scale_j(&self, s: &State) -> f64 {
        let c = self.constants();
        let trig = Trig::of(s);
        let (th2, rel) = (s.theta2_rad, s.theta3_rad - s.theta2_rad);
        kinetic_j(&c, &trig, s).abs()
            + self.base.potential_j(s.x1_m).abs()
            + 0.5 * self.hip_stiffness_n_m_per_rad * th2 * th2
            + 0.5 * self.neck_stiffness_n_m_per_rad * rel * rel
            + (self.gravity_m_per_s2 * c.b2 * trig.cos2).abs()
            + (self.gravity_m_per_s2 * c.b3 * trig.cos3).abs()
    }

    /// Eq. 25 and T + V together, from one set of sines and cosines.
    pub fn derived(&self, s: &State) -> Derived {
        self.derived_with(s, &Trig::of(s))
    }

    fn derived_with(&self, s: &State, trig: &Trig) -> Derived {
        let c = self.constants();
        let (l2, l3) = (self.torso.length_m, self.head.length_m);
        let (w2, w3) = (s.omega2_rad_per_s, s.omega3_rad_per_s);
        let v_sq = l2 * l2 * w2 * w2 + 0.25 * l3 * l3 * w3 * w3 + l2 * l3 * w2 * w3 * trig.cos23();
        let kinetic = kinetic_j(&c, trig, s);
        let (th2, rel) = (s.theta2_rad, s.theta3_rad - s.theta2_rad);
        let potential = self.base.potential_j(s.x1_m)
            + 0.5 * self.hip_stiffness_n_m_per_rad * th2 * th2
            + 0.5 * self.neck_stiffness_n_m_per_rad * rel * rel
            + self.gravity_m_per_s2 * (c.b2 * trig.cos2 + c.b3 * trig.cos3);
        // Under a contact law: the penetration, the force (on the branch the
        // penetration rate gives) and the elastic energy. Without one the head
        // passes through the panels unresisted, and a penetration would
        // describe nothing physical: all three are 0.
        let (penetration_m, contact_force, contact_energy_j) =
            match (&self.contact, &self.contact_law) {
                (Some(geometry), Some(_))
                    if geometry.clear_of_every_bound(self.head_center_rel_with(trig)) =>
                {
                    (0.0, [0.0; 2], 0.0)
                }
                (Some(geometry), Some(law)) if geometry.panels.len() == 1 => {
                    let p = contact::law::penetration(self, geometry, s);
                    let delta = p.1;
                    let force =
                        response_by_rate(self, geometry, law, s, p).map_or([0.0; 2], |r| r.force_n);
                    (delta, force, law.potential_j(delta))
                }
                // Every panel pushes: the largest penetration, the total
                // force's magnitude, every panel's elastic energy.
                (Some(geometry), Some(law)) => {
                    let (mut delta, mut force, mut energy) = (0.0f64, [0.0; 2], 0.0);
                    for c in contact::law::panel_contacts(self, geometry, law, s) {
                        delta = delta.max(c.delta_m);
                        force = [force[0] + c.force_n[0], force[1] + c.force_n[1]];
                        energy += law.potential_j(c.delta_m);
                    }
                    (delta, force, energy)
                }
                _ => (0.0, [0.0; 2], 0.0),
            };
        Derived {
            v_cg3_rel_m_per_s: v_sq.max(0.0).sqrt(),
            energy_j: kinetic + potential + contact_energy_j,
            penetration_m,
            contact_force_n: contact_force[0].hypot(contact_force[1]),
            contact_force_vec_n: contact_force,
        }
    }

    /// The absolute acceleration of the head centre: body 1's plus the
    /// centre's acceleration relative to body 1.
    pub fn head_center_acceleration_m_per_s2(&self, s: &State, a: &Accelerations) -> [f64; 2] {
        let trig = Trig::of(s);
        let l2 = self.torso.length_m;
        self.point_acceleration_with(s, a, &trig, l2, self.head_center_from_neck_m())
    }

    /// The absolute acceleration of a point `along2` up body 2 from the hip,
    /// plus `along3` up body 3 from the neck hinge (the chest: half of l2
    /// and 0; the head centre: l2 and its distance from the hinge).
    fn point_acceleration_with(
        &self,
        s: &State,
        a: &Accelerations,
        trig: &Trig,
        along2: f64,
        along3: f64,
    ) -> [f64; 2] {
        let (sin2, cos2, sin3, cos3) = (trig.sin2, trig.cos2, trig.sin3, trig.cos3);
        let (l2, d) = (along2, along3);
        let (w2, w3) = (s.omega2_rad_per_s, s.omega3_rad_per_s);
        let (e2, e3) = (a.eps2_rad_per_s2, a.eps3_rad_per_s2);
        [
            a.a1_m_per_s2 + l2 * (e2 * cos2 - w2 * w2 * sin2) + d * (e3 * cos3 - w3 * w3 * sin3),
            -l2 * (e2 * sin2 + w2 * w2 * cos2) - d * (e3 * sin3 + w3 * w3 * cos3),
        ]
    }
}

/// The head centre's position and velocity relative to body 1, the neck's
/// position and θ2's sine and cosine, from one [`Trig`]: what the contact
/// law asks of a state, by the same operations as
/// [`Model::head_center_rel_m`], [`Model::head_center_velocity_rel_m_per_s`]
/// and [`Model::neck_rel_m`] (so the same numbers).
#[derive(Clone, Copy, Debug)]
pub(crate) struct HeadKinematics {
    pub center: [f64; 2],
    pub velocity: [f64; 2],
    pub neck: [f64; 2],
    pub sin2: f64,
    pub cos2: f64,
}

impl Model {
    /// The model with its first panel moved by `dx` along x (tests that
    /// place a panel near the head's path).
    #[cfg(test)]
    pub(crate) fn with_first_panel_moved(mut self, dx: f64) -> Model {
        let geometry = self.contact.as_mut().expect("a model with a panel");
        let points: Vec<[f64; 2]> = geometry.panels[0]
            .points()
            .iter()
            .map(|p| [p[0] + dx, p[1]])
            .collect();
        geometry.panels[0] = contact::Panel::new("moved", &points).expect("a moved panel");
        self
    }

    /// The head's kinematics at `s`, whose sines and cosines are `trig`.
    pub(crate) fn head_kinematics(&self, s: &State, trig: &Trig) -> HeadKinematics {
        let (l2, d) = (self.torso.length_m, self.head_center_from_neck_m());
        let neck = [l2 * trig.sin2, l2 * trig.cos2];
        let w2 = s.omega2_rad_per_s * l2;
        let w3 = s.omega3_rad_per_s * d;
        HeadKinematics {
            center: [neck[0] + d * trig.sin3, neck[1] + d * trig.cos3],
            velocity: [
                w2 * trig.cos2 + w3 * trig.cos3,
                -(w2 * trig.sin2 + w3 * trig.sin3),
            ],
            neck,
            sin2: trig.sin2,
            cos2: trig.cos2,
        }
    }
}

/// T = ½ q̇ᵀ A(q) q̇.
fn kinetic_j(c: &equations::Constants, trig: &Trig, s: &State) -> f64 {
    let (v1, w2, w3) = (s.v1_m_per_s, s.omega2_rad_per_s, s.omega3_rad_per_s);
    0.5 * (c.total_mass * v1 * v1 + c.i2 * w2 * w2 + c.i3 * w3 * w3)
        + c.b2 * trig.cos2 * v1 * w2
        + c.b3 * trig.cos3 * v1 * w3
        + c.c * trig.cos23() * w2 * w3
}

/// Quantities derived from a state by the model's formulas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Derived {
    /// Eq. 25.
    pub v_cg3_rel_m_per_s: f64,
    /// T + V, with the contact law's elastic energy.
    pub energy_j: f64,
    /// Under a contact law, the head's largest penetration into a panel
    /// (0 when clear, and without a law).
    pub penetration_m: f64,
    /// The magnitude of the contact law's total force on the head, every
    /// panel's added (0 without a law).
    pub contact_force_n: f64,
    /// That total force on the head (x, y) \[N\], ground frame.
    pub contact_force_vec_n: [f64; 2],
}
