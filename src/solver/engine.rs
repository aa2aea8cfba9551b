//! The Rapier cross-check: the same occupant, built from the same
//! [`Model`], as rigid bodies on a reduced-coordinate multibody.
//!
//! ground ─prismatic x─ body 1 ─revolute (hip)─ body 2 ─revolute (neck)─ body 3
//!
//! Each body's frame sits at its CG with the model's mass and rod inertia;
//! there are no colliders, so nothing touches (contact is detected by our own
//! parry queries, not by Rapier). The springs are joint motors toward
//! position 0 with `MotorModel::ForceBased` (physical N/m and N·m/rad): k01
//! on the prismatic coordinate, k12 on the hip angle, k23 on the neck angle,
//! which is exactly the relative angle θ3 − θ2. The same motors' damping
//! carries the model's dampers, c01, c12 and c23 (0 unless the scenario sets
//! them): Rapier's motor force −k·q − c·q̇ on the joint's own coordinate and
//! rate is the model's −c12·ω2 at the hip and −c23·(ω3 − ω2) at the neck
//! (the sign flip of the coordinates cancels in the product). The energy
//! they dissipate, D, is integrated from the joints' rates at each step's
//! ends (trapezoidal: c·q̇² at both ends, averaged), for the guard's
//! balance E + D.
//!
//! **Why motors and not `set_spring`.** Both were measured on the paper
//! scenario (4 substeps, max error against a fine RK4 over 0.1 s):
//!
//! | dt | springs | θ2 rad | θ3 rad | ω3 rad/s | ΔE J |
//! |---|---|---|---|---|---|
//! | 1e-5 | `set_spring` | 6.16e-5 | 2.05e-4 | 1.31e-2 | −21.6 |
//! | 1e-5 | motors | 6.45e-5 | 1.57e-4 | 8.89e-3 | −21.9 |
//!
//! They tie on x1, v1, θ2 and energy (within 5 %); the motors are 1.3× more
//! accurate on θ3 and 1.5× on ω3, the channels with the tightest budgets, and
//! they are what the product's design card asks for. `tests/engine_validation.rs`
//! re-measures the θ3 difference.
//!
//! **Sign convention, stated once.** Rapier's angles are counter-clockwise
//! positive; the model's θ is clockwise (forward) positive. So the hip joint
//! coordinate is −θ2 and the neck joint coordinate is −(θ3 − θ2), and
//! `to_model` / `to_joints` are the only places that convert.
//!
//! **Pitfalls avoided** (see `shared/notes/rapier.md`): multibody angular
//! DOFs carry a default damping of 0.1 (zeroed); the root has 3 free DOFs until
//! forward kinematics runs, so coordinates and velocities are set after it,
//! at each link's `assembly_id`; state is read from the multibody's
//! generalized coordinates and velocities (rigid-body velocities lag a
//! substep, rigid-body angles wrap at ±π).
//!
//! **Through an impact** the contact force is explicit (computed at each
//! step's start, held over the step) on each touching panel's current
//! branch, the panels' forces added; a step longer than the force's
//! stability limit is split into 2, 4, … substeps of the scenario's step
//! (the same count in both runs of a Richardson pair), the force taken
//! afresh at each. The steps
//! land on every switch of the law (onset, the turn, reloading, release) and
//! on the head's passage between features of a panel, where the gap's
//! curvature jumps: a step that crossed one is taken again from the state
//! before it, ending on the switch. So each smooth piece of the motion is
//! stepped on its own, and with `richardson` the runs at dt and dt/2 (whose
//! steps halve the first run's exactly) extrapolate piece by piece.
//!
//! **Accelerations** are not Rapier's (`generalized_acceleration` omits motor
//! impulses): they are differences of the generalized velocities over the
//! engine's own steps, the derivative at the sample time of the polynomial
//! through up to five steps of the same smooth piece around it (two each
//! side; one-sided at t = 0 and next to a switch of the contact law).

use super::{EnergyRecord, RichardsonStop, SolveError, Solver, SolverKind, StepAdvice};
use crate::history::interp::Hermite;
use crate::history::{OutputGrid, Sample};
use crate::model::contact::law::{Branch, Mode, penetration_from, response_touching};
use crate::model::contact::{ContactEvent, Feature, Gap, parry_head_gap};
use crate::model::{Accelerations, Dynamics, Model, State};
use crate::scenario::EngineSettings;
use rapier2d_f64::prelude::*;
use std::collections::VecDeque;

/// The first contact as the engine sees it: the nearest panel's gap by
/// parry's query, independent of the analytic solver's exact distance.
fn parry_contact_event(
    model: &Model,
    geometry: &crate::model::contact::ContactGeometry,
    t_s: f64,
    state: &State,
) -> ContactEvent {
    let g = parry_head_gap(model, geometry, state);
    ContactEvent::with_gap(model, geometry, t_s, state, g)
}

/// Index of the translation along x in a joint's coordinates.
const AXIS_X: usize = JointAxis::LinX as usize;
/// Index of the rotation in a 2-D joint's coordinates.
const AXIS_ANGLE: usize = JointAxis::AngX as usize;

/// Joint coordinates (q_slide, q_hip, q_neck) from the model's (x1, θ2, θ3).
fn to_joints(x1: f64, theta2: f64, theta3: f64) -> [f64; 3] {
    [x1, -theta2, -(theta3 - theta2)]
}

/// The model's (x1, θ2, θ3) from joint coordinates (q_slide, q_hip, q_neck).
fn to_model(q: [f64; 3]) -> [f64; 3] {
    [q[0], -q[1], -(q[1] + q[2])]
}

/// The occupant inserted into a Rapier world.
///
/// **Under a pulse** body 1's motion is prescribed, and the world is the
/// car's frame: the hip is hinged to the fixed ground, and the pulse acts as
/// the uniform field −a1 it is in that frame (Rapier's gravity along x, set
/// each step to the pulse's mean deceleration over the step, so the field's
/// impulse is exactly the car's change of speed). Chosen over a kinematic
/// root or a velocity-driven slide: it needs no body 1 at all, and it is the
/// frame the paper's equations are written in (rows 2 and 3 with ẍ1 given).
struct RapierOccupant {
    world: PhysicsWorld,
    /// Any joint handle of the multibody (they all reach the same one).
    handle: MultibodyJointHandle,
    /// Link ids of the hip and neck joints.
    links: [usize; 2],
    /// Their offsets in the generalized coordinate and velocity vectors.
    dofs: [usize; 2],
    /// Body 1's slide (link id, offset), when body 1 is free.
    slide: Option<(usize, usize)>,
    /// Bodies 1 (when free), 2 and 3.
    bodies: (Option<RigidBodyHandle>, [RigidBodyHandle; 2]),
    /// The prescribed motion, under a pulse.
    pulse: Option<crate::model::Pulse>,
    gravity_m_per_s2: f64,
    /// Whether contact forces are set on the bodies (set by the last
    /// [`set_contact_forces`](Self::set_contact_forces) and not cleared).
    forces_set: bool,
}

impl RapierOccupant {
    fn new(model: &Model, substeps: u32) -> RapierOccupant {
        let l2 = model.torso.length_m;
        let d2 = model.torso.cg_from_joint_m();
        let d3 = model.head.cg_from_joint_m();
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, -model.gravity_m_per_s2);
        world.integration_parameters.num_solver_iterations = substeps as usize;
        // Rapier caps a body's speed at 400 m/s by default; the model has no
        // such cap, so the engine must not have one either.
        world.integration_parameters.normalized_max_linear_velocity = f64::MAX;
        // The stabilization pass corrects position drift of impulse joints and
        // contacts; a reduced-coordinate multibody without contacts has none.
        // Measured: identical results, 10 % less time.
        world
            .integration_parameters
            .num_internal_stabilization_iterations = 0;
        // The world has no colliders, so continuous collision detection has
        // nothing to act on; 0 switches it off (Rapier's global switch), so
        // no step walks the bodies for CCD flags. Measured: identical results.
        world.integration_parameters.max_ccd_substeps = 0;

        let body = |mass: f64, inertia: f64| {
            RigidBodyBuilder::dynamic()
                .can_sleep(false)
                .additional_mass_properties(MassProperties::new(Vector::ZERO, mass, inertia))
        };
        let ground = world.insert_body(RigidBodyBuilder::fixed());
        let b2 = world.insert_body(body(model.torso.mass_kg, model.torso.inertia_cg_kg_m2()));
        let b3 = world.insert_body(body(model.head.mass_kg, model.head.inertia_cg_kg_m2()));
        let hip = RevoluteJointBuilder::new()
            .local_anchor1(Vector::ZERO) // body 1's CG (the ground's origin under a pulse)
            .local_anchor2(Vector::new(0.0, -d2)) // lower end of body 2
            .contacts_enabled(false)
            .motor_model(MotorModel::ForceBased)
            .motor_position(
                0.0,
                model.hip_stiffness_n_m_per_rad,
                model.hip_damping_n_m_s_per_rad,
            );
        let neck = RevoluteJointBuilder::new()
            .local_anchor1(Vector::new(0.0, l2 - d2)) // top of body 2
            .local_anchor2(Vector::new(0.0, -d3)) // lower end of body 3
            .contacts_enabled(false)
            .motor_model(MotorModel::ForceBased)
            .motor_position(
                0.0,
                model.neck_stiffness_n_m_per_rad,
                model.neck_damping_n_m_s_per_rad,
            );
        let inserted = |h: Option<MultibodyJointHandle>| {
            h.expect("a chain of new dynamic bodies forms a valid multibody")
        };
        // Body 1 free: ground ─prismatic─ body 1 ─hip─ body 2; under a pulse
        // the hip is on the ground of the car's frame.
        let (b1, slide, hip_parent) = match model.base.spring_stiffness_n_per_m() {
            Some(stiffness_n_per_m) => {
                // Body 1 never rotates (the prismatic joint locks it); its
                // inertia is irrelevant but must be finite.
                let b1 = world.insert_body(body(model.body1_mass_kg, 1.0));
                let slide = PrismaticJointBuilder::new(Vector::X)
                    .contacts_enabled(false)
                    .motor_model(MotorModel::ForceBased)
                    .motor_position(0.0, stiffness_n_per_m, model.front_damping_n_s_per_m);
                (
                    Some(b1),
                    Some(inserted(world.insert_multibody_joint(ground, b1, slide))),
                    b1,
                )
            }
            None => (None, None, ground),
        };
        let handles = [
            inserted(world.insert_multibody_joint(hip_parent, b2, hip)),
            inserted(world.insert_multibody_joint(b2, b3, neck)),
        ];
        let link_of =
            |world: &PhysicsWorld, h| world.multibody_joints.get(h).expect("just inserted").1;
        let links = handles.map(|h| link_of(&world, h));
        let slide_link = slide.map(|h| link_of(&world, h));

        let (mb, _) = world
            .multibody_joints
            .get_mut(handles[0])
            .expect("just inserted");
        // Forward kinematics first: it makes the fixed ground the multibody's
        // fixed root, so the assembly ids below are final.
        mb.forward_kinematics(&world.bodies, true);
        let dof = |l: usize| mb.link(l).expect("link exists").assembly_id();
        let dofs = links.map(dof);
        let slide = slide_link.map(|l| (l, dof(l)));
        debug_assert_eq!(mb.ndofs(), 2 + usize::from(slide.is_some()));
        mb.damping_mut().fill(0.0);
        let mut occupant = RapierOccupant {
            world,
            handle: handles[0],
            links,
            dofs,
            slide,
            bodies: (b1, [b2, b3]),
            pulse: model.base.pulse().cloned(),
            gravity_m_per_s2: model.gravity_m_per_s2,
            forces_set: false,
        };
        // from joint coordinates all 0 to the initial state
        occupant.restore(&model.initial);
        occupant
    }

    /// One Rapier step of length `h` from time `t0`.
    fn step(&mut self, t0: f64, h: f64) {
        if let Some(pulse) = &self.pulse {
            // the car frame's field: minus the car's mean acceleration over
            // the step, so its impulse is exactly the car's change of speed
            let a1 = (pulse.v1_m_per_s(t0 + h) - pulse.v1_m_per_s(t0)) / h;
            self.world.gravity = Vector::new(-a1, -self.gravity_m_per_s2);
        }
        self.world.integration_parameters.dt = h;
        self.world.step();
    }

    /// Puts the occupant at state `s` (at the start, or back to take a step
    /// again): sets the
    /// multibody's generalized coordinates and velocities (all the state a
    /// step changes: the world has no colliders, its bodies never sleep,
    /// and multibody joint constraints start each step from zero impulses)
    /// and places the bodies by forward kinematics. Measured: a step taken
    /// again from here differs from the first by about 1 ulp of θ3.
    fn restore(&mut self, s: &State) {
        let (links, dofs, slide) = (self.links, self.dofs, self.slide);
        let (mb, _) = self
            .world
            .multibody_joints
            .get_mut(self.handle)
            .expect("the multibody lives as long as the world");
        let coord =
            |link: usize, axis: usize| mb.link(link).expect("link exists").joint().coords()[axis];
        let [_, q_hip, q_neck] = to_joints(s.x1_m, s.theta2_rad, s.theta3_rad);
        let [v_slide, w_hip, w_neck] =
            to_joints(s.v1_m_per_s, s.omega2_rad_per_s, s.omega3_rad_per_s);
        let mut displacement = vec![0.0; mb.ndofs()];
        displacement[dofs[0]] = q_hip - coord(links[0], AXIS_ANGLE);
        displacement[dofs[1]] = q_neck - coord(links[1], AXIS_ANGLE);
        if let Some((link, d)) = slide {
            displacement[d] = s.x1_m - coord(link, AXIS_X);
        }
        mb.apply_displacements(&displacement);
        mb.forward_kinematics(&self.world.bodies, false);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        let mut velocity = mb.generalized_velocity_mut();
        velocity[dofs[0]] = w_hip;
        velocity[dofs[1]] = w_neck;
        if let Some((_, d)) = slide {
            velocity[d] = v_slide;
        }
    }

    /// Sets the contact forces for the next step: each on body 3 at its
    /// point (world frame) and its reaction on body 1 through the panel;
    /// none clears them. Rapier keeps user forces until they are reset.
    fn set_contact_forces(&mut self, contacts: &[PointForce]) {
        // none to clear and none to set: the bodies are left untouched (a
        // body taken mutably is marked modified, which every step then
        // processes as a user change)
        if contacts.is_empty() && !self.forces_set {
            return;
        }
        self.forces_set = !contacts.is_empty();
        let (b1, [_, b3]) = self.bodies;
        // `reset_forces` clears only the force: the moment that
        // `add_force_at_point` adds about the CG is kept (and would pile up
        // step after step) until `reset_torques` clears it too.
        for body in b1.into_iter().chain([b3]) {
            self.world.bodies[body].reset_forces(false);
            self.world.bodies[body].reset_torques(false);
        }
        for (f, p) in contacts {
            let point = Vector::new(p[0], p[1]);
            self.world.bodies[b3].add_force_at_point(Vector::new(f[0], f[1]), point, true);
            // the reaction through the panel; a prescribed body 1 takes it
            if let Some(b1) = b1 {
                self.world.bodies[b1].add_force_at_point(Vector::new(-f[0], -f[1]), point, true);
            }
        }
    }

    /// Where body 1's frame sits in the world along x: at x1 when body 1
    /// is free, at the origin in the car's frame under a pulse.
    fn body1_offset_m(&self, s: &State) -> f64 {
        if self.pulse.is_some() { 0.0 } else { s.x1_m }
    }

    /// The model's state at time `t`, from the multibody's generalized
    /// coordinates (and the pulse's x1, v1 under a pulse).
    fn state(&self, t: f64) -> State {
        let (mb, _) = self
            .world
            .multibody_joints
            .get(self.handle)
            .expect("the multibody lives as long as the world");
        let coord =
            |link: usize, axis: usize| mb.link(link).expect("link exists").joint().coords()[axis];
        let v = mb.generalized_velocity();
        let (x1, v1) = match (&self.pulse, self.slide) {
            (Some(p), _) => (p.x1_m(t), p.v1_m_per_s(t)),
            (None, Some((link, dof))) => (coord(link, AXIS_X), v[dof]),
            (None, None) => unreachable!("body 1 is either free or prescribed"),
        };
        let [_, theta2, theta3] = to_model([
            0.0,
            coord(self.links[0], AXIS_ANGLE),
            coord(self.links[1], AXIS_ANGLE),
        ]);
        let [_, omega2, omega3] = to_model([0.0, v[self.dofs[0]], v[self.dofs[1]]]);
        State {
            x1_m: x1,
            theta2_rad: theta2,
            theta3_rad: theta3,
            v1_m_per_s: v1,
            omega2_rad_per_s: omega2,
            omega3_rad_per_s: omega3,
        }
    }
}

/// The engine's steps: each output interval split into equal steps no
/// longer than `max_step` (as the analytic solver does), so steps land on
/// every output time; past the end, steps of the last length (used only for
/// the differences at t_end).
struct Schedule {
    grid: OutputGrid,
    max_step: f64,
    /// Each step of `max_step` is split into this many (2 for the run at
    /// dt/2 of a Richardson pair, so its steps halve the other's exactly).
    refine: u64,
    /// A step after a switch shorter than this joins the step before it
    /// \[s\].
    min_step: f64,
    /// Current output interval: from time(k) to time(k + 1).
    k: usize,
    /// Steps taken in it, and how many it has.
    j: u64,
    n: u64,
    h: f64,
    t_start: f64,
}

impl Schedule {
    fn new(grid: OutputGrid, max_step: f64, refine: u64, min_step: f64) -> Schedule {
        let mut s = Schedule {
            grid,
            max_step,
            refine,
            min_step,
            k: 0,
            j: 0,
            n: 0,
            h: max_step,
            t_start: 0.0,
        };
        s.enter(0);
        s
    }

    fn enter(&mut self, k: usize) {
        self.k = k;
        self.j = 0;
        if k + 1 < self.grid.len() {
            let (t0, t1) = (self.grid.time(k), self.grid.time(k + 1));
            self.n = self.refine * super::ode::steps_between(t0, t1, self.max_step);
            self.h = (t1 - t0) / self.n as f64;
            self.t_start = t0;
        } else {
            // beyond t_end: keep the last step length
            self.n = u64::MAX;
            self.t_start = self.grid.t_end_s();
        }
    }

    /// The output interval the next step lies in.
    fn interval(&self) -> usize {
        self.k
    }

    /// The step that began in interval `k` ended early, at `t` (a switch of
    /// the contact law): the steps go on from `t` at the interval's step
    /// length, and the last is shortened to land on the interval's end. So
    /// the steps stay a fixed share of dt everywhere but in the two around
    /// each switch, which the Richardson pair needs (re-splitting the rest
    /// of the interval into equal steps made their length depend on where
    /// the switch fell: an error of first order, not smooth in dt).
    fn restart(&mut self, k: usize, t: f64) {
        self.enter(k);
        self.t_start = t;
        if k + 1 < self.grid.len() {
            let span = (self.grid.time(k + 1) - t) / self.h;
            self.n = (span - self.min_step / self.h).ceil().max(1.0) as u64;
        }
    }

    /// The next step: its length and the time it ends at (exactly an output
    /// time when it closes an interval).
    fn next(&mut self) -> (f64, f64) {
        let start = self.t_start + self.j as f64 * self.h;
        self.j += 1;
        let t = if self.j == self.n {
            let t = self.grid.time(self.k + 1);
            self.enter(self.k + 1);
            t
        } else {
            self.t_start + self.j as f64 * self.h
        };
        (t - start, t)
    }
}

/// At most [`WINDOW`] indices into a run's window (a stencil, the states
/// chosen for one), on the stack: a sample's stencils were a third of the
/// engine's allocations outside Rapier.
#[derive(Clone, Copy, Debug)]
struct Indices {
    at: [usize; WINDOW],
    len: usize,
}

impl Indices {
    const EMPTY: Indices = Indices {
        at: [0; WINDOW],
        len: 0,
    };

    fn push(&mut self, j: usize) {
        self.at[self.len] = j;
        self.len += 1;
    }
}

impl std::ops::Deref for Indices {
    type Target = [usize];
    fn deref(&self) -> &[usize] {
        &self.at[..self.len]
    }
}

impl FromIterator<usize> for Indices {
    fn from_iter<I: IntoIterator<Item = usize>>(iter: I) -> Indices {
        let mut out = Indices::EMPTY;
        iter.into_iter().for_each(|j| out.push(j));
        out
    }
}

/// The derivatives at `t` of the Lagrange basis over distinct `times` (at
/// most [`WINDOW`]), kept as ℓ_j'(t) = numerator_j / denominator_j: the
/// slopes of several channels through the same times share them.
struct SlopeBasis {
    numerator: [f64; WINDOW],
    denominator: [f64; WINDOW],
    n: usize,
}

impl SlopeBasis {
    fn new(times: &[f64], t: f64) -> SlopeBasis {
        let n = times.len();
        let mut basis = SlopeBasis {
            numerator: [0.0; WINDOW],
            denominator: [0.0; WINDOW],
            n,
        };
        for j in 0..n {
            let tj = times[j];
            basis.denominator[j] = (0..n).filter(|&m| m != j).map(|m| tj - times[m]).product();
            // ℓ_j'(t) = Σ_m Π_{l ≠ j, m} (t − t_l) / Π_{l ≠ j} (t_j − t_l)
            basis.numerator[j] = (0..n)
                .filter(|&m| m != j)
                .map(|m| {
                    (0..n)
                        .filter(|&l| l != j && l != m)
                        .map(|l| t - times[l])
                        .product::<f64>()
                })
                .sum();
        }
        basis
    }

    /// Σ y_j·ℓ_j'(t) of the values `y(j)` at the times.
    fn slope(&self, y: impl Fn(usize) -> f64) -> f64 {
        let mut slope = 0.0;
        for j in 0..self.n {
            slope += y(j) * self.numerator[j] / self.denominator[j];
        }
        slope
    }
}

/// The derivative at `t` of the polynomial through (time, value) points
/// (distinct times, at most [`WINDOW`]): Σ y_j·ℓ_j'(t) over the Lagrange
/// basis ℓ_j.
#[cfg(test)]
fn lagrange_slope(points: &[(f64, f64)], t: f64) -> f64 {
    let times: Vec<f64> = points.iter().map(|p| p.0).collect();
    SlopeBasis::new(&times, t).slope(|j| points[j].1)
}

/// The value at `t` of the polynomial through (time, value) points
/// (distinct times): Σ y_j·ℓ_j(t) over the Lagrange basis ℓ_j.
fn lagrange_value(points: &[(f64, f64)], t: f64) -> f64 {
    points
        .iter()
        .enumerate()
        .map(|(j, &(tj, yj))| {
            let basis: f64 = points
                .iter()
                .enumerate()
                .filter(|&(m, _)| m != j)
                .map(|(_, &(tm, _))| (t - tm) / (tj - tm))
                .product();
            yj * basis
        })
        .sum()
}

/// The state at `t` between two step states: cubic Hermite for the
/// coordinates (their derivatives are the velocities), linear for the
/// velocities (the engine is first-order accurate anyway).
fn interpolate_state(a: (f64, State), b: (f64, State), t: f64) -> State {
    let (ya, yb) = (a.1.to_array(), b.1.to_array());
    let s = (t - a.0) / (b.0 - a.0);
    let y: [f64; 6] = std::array::from_fn(|i| {
        if i < 3 {
            Hermite {
                t0: a.0,
                t1: b.0,
                y0: ya[i],
                y1: yb[i],
                d0: ya[i + 3],
                d1: yb[i + 3],
            }
            .value(t)
        } else {
            ya[i] + s * (yb[i] - ya[i])
        }
    });
    State::from_array(&y)
}

/// A force and the world point it acts at.
type PointForce = ([f64; 2], [f64; 2]);

/// The explicit contact force's longest stable step at a state, over the
/// touching panels (their forces add, so do their stiffnesses and
/// dampers): the law's local stiffness e·k·δ^(e−1) and damping on the
/// head's least effective mass (`limits::least_contact_mass_kg`) keep ω·h
/// within [`limits::EXPLICIT_MAX_OMEGA_DT`] of the damped bound, and
/// friction's slip damping μ·F_n/v_reg keeps h·c/m ≤ 1 (half its explicit
/// bound 2). `touching`: per touching panel, (δ, F_n).
fn explicit_step_limit(
    law: &crate::model::contact::law::ContactLaw,
    mass: f64,
    touching: &[(f64, f64)],
) -> f64 {
    use super::limits::{EXPLICIT_MAX_OMEGA_DT, explicit_stability_omega_dt};
    let (mut k, mut slip) = (0.0, 0.0);
    for &(delta, f_n) in touching {
        k += super::limits::ContactSpring::of(law, mass, delta).stiffness_n_per_m;
        slip += law.friction * f_n / crate::model::contact::law::FRICTION_SLIP_M_PER_S;
    }
    let c = law.damping_n_s_per_m * touching.len() as f64;
    let omega = (k / mass).sqrt();
    let zeta = c / (2.0 * (k * mass).sqrt());
    let spring = if omega > 0.0 {
        EXPLICIT_MAX_OMEGA_DT * explicit_stability_omega_dt(zeta) / 2.0 / omega
    } else {
        f64::INFINITY
    };
    let friction = if slip > 0.0 {
        EXPLICIT_MAX_OMEGA_DT * mass / slip
    } else {
        f64::INFINITY
    };
    spring.min(friction)
}

/// While no panel touches, the gap's lower bound above which a step's end
/// is not given to parry \[m\]: any positive bound would do (it proves the
/// gap positive); a millimetre leaves the round-off of parry's distance far
/// behind.
const GAP_SKIP_FLOOR_M: f64 = 1e-3;

/// The most substeps the engine splits one step into for the contact
/// (a power of two): below dt/4096 the law is not a stiffness a step can
/// follow, and the run stops naming the law, not a step.
const MAX_CONTACT_SUBSTEPS: u64 = 1 << 12;

/// Time resolution of the contact crossing inside a step \[s\].
const CONTACT_ROOT_TOL_S: f64 = 1e-12;

/// A switch of the contact law closer than this share of a step to the
/// step's start or end is taken there, not by a step of its own: a step of
/// a few ulps would make Rapier's spring compliance 1/(k·h²) overflow into
/// a rigid joint (see `limits`), and misplacing the switch by at most this
/// share of a step costs less than the step's own error.
const SWITCH_SNAP: f64 = 1e-3;

/// The shortest step the engine takes after a switch \[s\]: a share
/// [`SWITCH_SNAP`] of the step, and long enough that every spring keeps
/// k·(h/substeps)² a hundred times above Rapier's cut-off to rigid.
fn min_switch_step_s(model: &Model, dt_s: f64, substeps: u32) -> f64 {
    let k_min = [
        Some(model.hip_stiffness_n_m_per_rad),
        Some(model.neck_stiffness_n_m_per_rad),
        model.base.spring_stiffness_n_per_m(),
    ]
    .into_iter()
    .flatten()
    .filter(|k| *k > 0.0)
    .fold(f64::INFINITY, f64::min);
    let floor =
        f64::from(substeps) * (100.0 * super::limits::ENGINE_MIN_SPRING_K_H2 / k_min).sqrt();
    (SWITCH_SNAP * dt_s).max(if floor.is_finite() { floor } else { 0.0 })
}

/// The time in `[t0, t1]` at which `f` turns from > 0 to ≤ 0, given
/// f(t0) > 0 ≥ f(t1) (the integrators' bracketed root finder).
fn first_root(f: impl Fn(f64) -> f64, t0: f64, t1: f64) -> f64 {
    let g = |s: f64| f(t0 + s);
    t0 + super::ode::bracketed_root(g, f(t0), t1 - t0, f(t1), CONTACT_ROOT_TOL_S)
}

/// Where the contact law switches inside a step, and to what: the first
/// zero of the current mode's event on the cubic through the gaps and their
/// rates at both ends (`gap`), the same events the analytic solver locates:
/// onset (gap = 0), the turn (δ̇ = −ġ = 0), release (δ = 0) or reloading.
fn switch_in(mode: Mode, gap: &Hermite) -> Option<(f64, Mode)> {
    let (t0, t1) = (gap.t0, gap.t1);
    let at = |t: f64, released: bool| (t, mode.after_event(released));
    match mode {
        Mode::Free => {
            (gap.y0 > 0.0 && gap.y1 <= 0.0).then(|| at(first_root(|t| gap.value(t), t0, t1), false))
        }
        Mode::Touching(Branch::Loading) => (gap.d0 < 0.0 && gap.d1 >= 0.0)
            .then(|| at(first_root(|t| -gap.slope(t), t0, t1), false)),
        Mode::Touching(Branch::Unloading) => {
            let release = (gap.y0 < 0.0 && gap.y1 >= 0.0)
                .then(|| at(first_root(|t| -gap.value(t), t0, t1), true));
            let reload = (gap.d0 > 0.0 && gap.d1 <= 0.0)
                .then(|| at(first_root(|t| gap.slope(t), t0, t1), false));
            earliest(release, reload)
        }
    }
}

/// The times of the onsets and releases in `intervals`, in order.
fn switch_times(intervals: &[(f64, Option<f64>)]) -> impl Iterator<Item = f64> + '_ {
    intervals
        .iter()
        .flat_map(|i| std::iter::once(i.0).chain(i.1))
}

/// The earlier of two possible events.
fn earliest<T>(a: Option<(f64, T)>, b: Option<(f64, T)>) -> Option<(f64, T)> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
        (a, b) => a.or(b),
    }
}

/// Step states kept for the differences: two on each side of an output
/// time, and room for the steps a switch of the law adds.
const WINDOW: usize = 8;

/// What changes at an event of a panel while the law acts.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Switch {
    /// The law's mode on the panel.
    Law(Mode),
    /// The panel's feature nearest the head's centre.
    Feature(Feature),
}

/// The contact forces to hold over a (sub)step and the longest step they
/// are stable over \[s\].
struct Forces {
    points: Vec<PointForce>,
    limit_s: f64,
}

/// A run's sample: state, accelerations, and the prescribed motion's work
/// and the dampers' dissipation.
type SampleParts = (State, Accelerations, [f64; 2]);

/// One engine run at one step length.
struct EngineRun<'m> {
    model: &'m Model,
    occupant: RapierOccupant,
    schedule: Schedule,
    /// The latest step states, oldest first: at most three are kept.
    window: VecDeque<(f64, State)>,
    /// Under a pulse: the prescribed motion's work at each window state.
    works: VecDeque<f64>,
    /// The dampers' dissipation D at each window state.
    damped: VecDeque<f64>,
    /// The smooth piece of the motion the step to each window state was
    /// in: a new piece begins at every switch of the contact law.
    pieces: VecDeque<u32>,
    /// The current piece.
    piece: u32,
    /// The time each piece after the first begins at: piece p + 1 begins
    /// at `boundaries[p]`.
    boundaries: Vec<f64>,
    dynamics: Dynamics,
    dt_s: f64,
    /// The scenario's step (the coarse run's): the contact's substeps are
    /// counted against it, so the runs at dt and dt/2 split alike.
    dt_ref_s: f64,
    /// Without a law, while watching for the first contact: the head's gap
    /// last computed (by parry). With it or `gaps`, the angles (θ2, θ3)
    /// they were computed at, and whether that was the latest step's state
    /// (see [`watch_first_contact`](Self::watch_first_contact)).
    gap: Option<Gap>,
    gap_at: [f64; 2],
    gap_is_latest: bool,
    /// [`GAP_SKIP_FLOOR_M`]; infinite in tests, to check without the bound.
    gap_skip_floor_m: f64,
    /// The times parry was asked for the gaps (without a law while
    /// watching, under one at every step end not skipped).
    gap_queries: u64,
    /// Under a law: the head's gap to every panel at the latest step where
    /// parry was asked (at every step while a panel touches).
    gaps: Vec<Gap>,
    contact: Option<ContactEvent>,
    /// Under a law, per panel: the law's mode, switched at its events, where
    /// the steps land (so each smooth piece of the motion is stepped on its
    /// own, and the runs at dt and dt/2 extrapolate piece by piece).
    modes: Vec<Mode>,
    /// Per panel while touching: its feature nearest the head's centre,
    /// whose changes are events too.
    features: Vec<Option<Feature>>,
    /// Under a law: (onset, release) of every contact with any panel.
    intervals: Vec<(f64, Option<f64>)>,
    /// The same per panel.
    panel_intervals: Vec<Vec<(f64, Option<f64>)>>,
    stop_at_contact: bool,
    /// Under a law: the head's least effective mass on a panel, for the
    /// explicit force's step limit.
    contact_mass_kg: Option<f64>,
    /// Substeps taken in steps split for the contact.
    substeps: u64,
    /// The latest window state's momentum along x (under a pulse) and the
    /// dampers' power (when damped), each 0 when not needed: the next
    /// step's start, computed once.
    back_rates: [f64; 2],
}

impl<'m> EngineRun<'m> {
    /// [`back_rates`](Self::back_rates) of state `s`.
    fn rates(&self, s: &State) -> [f64; 2] {
        [
            if self.occupant.pulse.is_some() {
                self.dynamics.momentum_x(s)
            } else {
                0.0
            },
            if self.model.is_damped() {
                self.model.damping_power_w(s)
            } else {
                0.0
            },
        ]
    }

    /// A run whose steps split each of `settings.dt_s` into `refine`.
    fn new(
        model: &'m Model,
        settings: &EngineSettings,
        refine: u64,
        grid: OutputGrid,
        stop_at_contact: bool,
    ) -> EngineRun<'m> {
        let dt_s = settings.dt_s / refine as f64;
        let occupant = RapierOccupant::new(model, settings.substeps);
        let state = occupant.state(0.0);
        let mut window = VecDeque::with_capacity(WINDOW + 1);
        window.push_back((0.0, state));
        let law = model.contact_law.is_some();
        let center = model.head_center_rel_m(&state);
        let gap = model
            .contact
            .as_ref()
            .filter(|_| !law)
            .map(|g| parry_head_gap(model, g, &state));
        let gaps = match (&model.contact, law) {
            (Some(geometry), true) => geometry.parry_gaps(center),
            _ => Vec::new(),
        };
        // a run that starts touching starts loading (the analytic solver's
        // limits refuse a start inside a panel)
        let modes: Vec<Mode> = gaps
            .iter()
            .map(|g| {
                if g.distance_m <= 0.0 {
                    Mode::Touching(Branch::Loading)
                } else {
                    Mode::Free
                }
            })
            .collect();
        let features = modes
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let geometry = model.contact.as_ref()?;
                (*m != Mode::Free).then(|| geometry.panels[i].feature(center))
            })
            .collect();
        let panels = gaps.len();
        let mut run = EngineRun {
            model,
            works: VecDeque::from([0.0]),
            damped: VecDeque::from([0.0]),
            pieces: VecDeque::from([0]),
            piece: 0,
            boundaries: Vec::new(),
            dynamics: model.dynamics(),
            modes,
            features,
            gap,
            gap_at: [state.theta2_rad, state.theta3_rad],
            gap_is_latest: true,
            gap_skip_floor_m: GAP_SKIP_FLOOR_M,
            gap_queries: 0,
            gaps,
            occupant,
            schedule: Schedule::new(
                grid,
                settings.dt_s,
                refine,
                min_switch_step_s(model, dt_s, settings.substeps),
            ),
            window,
            dt_s,
            dt_ref_s: settings.dt_s,
            contact: None,
            intervals: Vec::new(),
            panel_intervals: vec![Vec::new(); panels],
            stop_at_contact,
            contact_mass_kg: super::limits::least_contact_mass_kg(model),
            substeps: 0,
            back_rates: [0.0; 2],
        };
        run.back_rates = run.rates(&state);
        run
    }

    /// Steps the occupant from `before` by `h` to time `t`, under `forces`
    /// (the contact's at `before`, `None` while nothing touches). When the
    /// contact's stable step is shorter than the scenario's, the step is
    /// split into 2, 4, … equal substeps, the forces taken afresh at each
    /// (a power of two of the scenario's step, so the runs at dt and dt/2
    /// split alike and extrapolate); a law that stiffens as it acts splits
    /// the rest of the step further.
    fn take_step(
        &mut self,
        before: (f64, State),
        h: f64,
        t: f64,
        forces: Option<Forces>,
    ) -> Result<(f64, State), SolveError> {
        let Some(forces) = forces else {
            return self.rapier_step(before.0, h, t, &[]);
        };
        let mut n = self.substeps_for(before.0, forces.limit_s)?;
        if n == 1 {
            return self.rapier_step(before.0, h, t, &forces.points);
        }
        let (t0, mut state, mut forces) = (before.0, before.1, forces);
        let mut j = 0u64;
        while j < n {
            let t_j = t0 + h * (j as f64 / n as f64);
            if j > 0 {
                let geometry = self.model.contact.as_ref().expect("a law has panels");
                let gaps = geometry.parry_gaps(self.model.head_center_rel_m(&state));
                forces = self
                    .contact_forces(&state, &gaps)
                    .expect("touching while substepping");
                let needed = self.substeps_for(t_j, forces.limit_s)?;
                while n < needed {
                    n *= 2;
                    j *= 2;
                }
            }
            let t_next = if j + 1 == n {
                t
            } else {
                t0 + h * ((j + 1) as f64 / n as f64)
            };
            state = self
                .rapier_step(t_j, t_next - t_j, t_next, &forces.points)?
                .1;
            self.substeps += 1;
            j += 1;
        }
        Ok((t, state))
    }

    /// One Rapier step of `h` from `t0` under the contact forces `points`.
    fn rapier_step(
        &mut self,
        t0: f64,
        h: f64,
        t: f64,
        points: &[PointForce],
    ) -> Result<(f64, State), SolveError> {
        self.occupant.set_contact_forces(points);
        self.occupant.step(t0, h);
        let state = self.occupant.state(t);
        if !state.is_finite() {
            return Err(SolveError::NonFinite {
                solver: SolverKind::Engine,
                t_s: t0,
                step: StepAdvice::fixed(SolverKind::Engine, self.dt_s),
            });
        }
        Ok((t, state))
    }

    /// The substeps per step the contact's stable step `limit_s` asks for:
    /// the least power of two that splits the scenario's step within it.
    fn substeps_for(&self, t: f64, limit_s: f64) -> Result<u64, SolveError> {
        if self.dt_ref_s <= limit_s {
            return Ok(1);
        }
        let mut n = 2u64;
        while self.dt_ref_s / n as f64 > limit_s {
            if n >= MAX_CONTACT_SUBSTEPS {
                return Err(SolveError::ContactTooStiff {
                    solver: SolverKind::Engine,
                    t_s: t,
                    substep_s: limit_s,
                    most: MAX_CONTACT_SUBSTEPS,
                    dt_s: self.dt_ref_s,
                });
            }
            n *= 2;
        }
        Ok(n)
    }

    fn step(&mut self) -> Result<(), SolveError> {
        let k = self.schedule.interval();
        let (h, t) = self.schedule.next();
        let before = *self.window.back().expect("the window is never empty");
        let law = self.model.contact_law.is_some();
        let forces = if law {
            self.contact_forces(&before.1, &self.gaps)
        } else {
            None
        };
        let mut after = self.take_step(before, h, t, forces)?;
        let mut piece = self.piece;
        if law {
            (after, piece) = self.land_on_switch(before, after, k)?;
        }
        // Under a pulse, the work the prescribed motion did over the step:
        // the mean speed times the occupant's change of momentum along x.
        let state = after.1;
        let ([momentum_0, power_0], rates) = (self.back_rates, self.rates(&state));
        let work = *self.works.back().expect("one per window state")
            + if self.occupant.pulse.is_some() {
                0.5 * (before.1.v1_m_per_s + state.v1_m_per_s) * (rates[0] - momentum_0)
            } else {
                0.0
            };
        // The dampers' dissipation over the step, by the trapezoid on the
        // joints' rates at its ends (none undamped).
        let damped = *self.damped.back().expect("one per window state")
            + if self.model.is_damped() {
                0.5 * (after.0 - before.0) * (power_0 + rates[1])
            } else {
                0.0
            };
        self.back_rates = rates;
        if self.window.len() == WINDOW {
            self.window.pop_front();
            self.works.pop_front();
            self.damped.pop_front();
            self.pieces.pop_front();
        }
        self.window.push_back(after);
        self.works.push_back(work);
        self.damped.push_back(damped);
        self.pieces.push_back(piece);
        if !law {
            self.watch_first_contact(before, after);
        }
        Ok(())
    }

    /// The cubic of the head's gap over a step, from the gaps and their
    /// rates ġ = n·v at both ends.
    fn gap_cubic(&self, before: (f64, State), g0: Gap, after: (f64, State), g1: Gap) -> Hermite {
        let rate =
            |g: &Gap, s: &State| g.rate_m_per_s(self.model.head_center_velocity_rel_m_per_s(s));
        Hermite {
            t0: before.0,
            t1: after.0,
            y0: g0.distance_m,
            y1: g1.distance_m,
            d0: rate(&g0, &before.1),
            d1: rate(&g1, &after.1),
        }
    }

    /// The earliest switch of any panel inside a step, from each panel's
    /// gaps at both ends, and every other panel's switch at the same time
    /// (identical panels switch together): (time, [(panel, switch)]).
    fn switches_in(
        &self,
        before: (f64, State),
        g0s: &[Gap],
        after: (f64, State),
        g1s: &[Gap],
    ) -> Option<(f64, Vec<(usize, Switch)>)> {
        let mut found: Vec<(f64, usize, Switch)> = Vec::new();
        for i in 0..self.modes.len() {
            let cubic = self.gap_cubic(before, g0s[i], after, g1s[i]);
            let law = switch_in(self.modes[i], &cubic).map(|(t, m)| (t, Switch::Law(m)));
            if let Some((t, switch)) = earliest(law, self.feature_switch(i, before, after)) {
                found.push((t, i, switch));
            }
        }
        let t_c = found.iter().map(|f| f.0).fold(f64::INFINITY, f64::min);
        (t_c.is_finite()).then(|| {
            let at_once = found
                .iter()
                .filter(|f| f.0 <= t_c + CONTACT_ROOT_TOL_S)
                .map(|f| (f.1, f.2))
                .collect();
            (t_c, at_once)
        })
    }

    /// Under a law, after a step from `before` to `after`: when the law
    /// switched inside it on some panel, the step is taken again from
    /// `before`, shorter, to end on the switch, and the rest of output
    /// interval `k` is stepped afresh from there. Returns the state the step
    /// ended at and the smooth piece the step was in.
    fn land_on_switch(
        &mut self,
        before: (f64, State),
        after: (f64, State),
        k: usize,
    ) -> Result<((f64, State), u32), SolveError> {
        let piece = self.piece;
        let geometry = self.model.contact.as_ref().expect("a law has panels");
        // While every panel is free, a free panel switches only where its
        // gap is ≤ 0 at a step's end: where the bound proves every gap
        // positive after the step (see `watch_first_contact`), parry is not
        // asked and nothing switches, as asking would have found.
        if self.modes.iter().all(|m| *m == Mode::Free) {
            let least = self
                .gaps
                .iter()
                .map(|g| g.distance_m)
                .fold(f64::INFINITY, f64::min);
            if self.skips_gap_check(least, &after.1) {
                return Ok((after, piece));
            }
        }
        let g0s = if self.gap_is_latest {
            std::mem::take(&mut self.gaps)
        } else {
            self.gap_queries += 1;
            geometry.parry_gaps(self.model.head_center_rel_m(&before.1))
        };
        self.gap_queries += 1;
        let g1s = geometry.parry_gaps(self.model.head_center_rel_m(&after.1));
        let Some((t_c, next)) = self.switches_in(before, &g0s, after, &g1s) else {
            self.set_gaps(g1s, &after.1);
            return Ok((after, piece));
        };
        let h = after.0 - before.0;
        let min_step = self.schedule.min_step;
        if t_c - before.0 <= min_step {
            // at the step's start: take the whole step again in the new mode
            self.occupant.restore(&before.1);
            self.switch(before.0, &next, &before.1, &g0s);
            let forces = self.contact_forces(&before.1, &g0s);
            let after = self.take_step(before, h, after.0, forces)?;
            let gaps = geometry.parry_gaps(self.model.head_center_rel_m(&after.1));
            self.set_gaps(gaps, &after.1);
            return Ok((after, self.piece));
        }
        if after.0 - t_c <= min_step {
            self.switch(after.0, &next, &after.1, &g1s);
            self.set_gaps(g1s, &after.1);
            return Ok((after, piece));
        }
        self.occupant.restore(&before.1);
        let forces = self.contact_forces(&before.1, &g0s);
        let landed = self.take_step(before, t_c - before.0, t_c, forces)?;
        self.schedule.restart(k, t_c);
        let gaps = geometry.parry_gaps(self.model.head_center_rel_m(&landed.1));
        self.switch(t_c, &next, &landed.1, &gaps);
        self.set_gaps(gaps, &landed.1);
        Ok((landed, piece))
    }

    /// Under a law: `gaps`, every panel's at the window's latest state `s`.
    fn set_gaps(&mut self, gaps: Vec<Gap>, s: &State) {
        self.gaps = gaps;
        self.gap_at = [s.theta2_rad, s.theta3_rad];
        self.gap_is_latest = true;
    }

    /// Whether the gap after a step to state `s` is proven positive, so
    /// parry need not be asked: `least_m`, the least gap last computed, less
    /// the head centre's largest travel since, l2·|Δθ2| + |d|·|Δθ3|
    /// (relative to body 1, which carries the panels; a chord is no longer
    /// than its arc), above [`GAP_SKIP_FLOOR_M`]. When it is, the gaps kept
    /// are no longer the latest state's.
    fn skips_gap_check(&mut self, least_m: f64, s: &State) -> bool {
        let travel = self.model.torso.length_m * (s.theta2_rad - self.gap_at[0]).abs()
            + self.model.head_center_from_neck_m().abs() * (s.theta3_rad - self.gap_at[1]).abs();
        let skip = least_m - travel > self.gap_skip_floor_m;
        if skip {
            self.gap_is_latest = false;
        }
        skip
    }

    /// Where the feature of panel `panel` nearest the head's centre changes
    /// inside a step, while touching it: the margin of its region on the
    /// cubic through the centre's positions and velocities at both ends.
    fn feature_switch(
        &self,
        panel: usize,
        before: (f64, State),
        after: (f64, State),
    ) -> Option<(f64, Switch)> {
        let feature = self.features[panel]?;
        let panel_shape = &self.model.contact.as_ref()?.panels[panel];
        let (c0, c1) = (
            self.model.head_center_rel_m(&before.1),
            self.model.head_center_rel_m(&after.1),
        );
        let (v0, v1) = (
            self.model.head_center_velocity_rel_m_per_s(&before.1),
            self.model.head_center_velocity_rel_m_per_s(&after.1),
        );
        let center = |t: f64| -> [f64; 2] {
            std::array::from_fn(|i| {
                Hermite {
                    t0: before.0,
                    t1: after.0,
                    y0: c0[i],
                    y1: c1[i],
                    d0: v0[i],
                    d1: v1[i],
                }
                .value(t)
            })
        };
        let margin = |t: f64| panel_shape.feature_margin(feature, center(t));
        if !(margin(before.0).0 > 0.0 && margin(after.0).0 <= 0.0) {
            return None;
        }
        let t = first_root(|t| margin(t).0, before.0, after.0);
        Some((t, Switch::Feature(margin(t).1)))
    }

    /// The panels' switches `next` happen at `t` (state `s`, the gaps there
    /// `gaps`): contacts begin and end here, and the first one is reported.
    /// Nothing past t_end happened in the run (the steps beyond only serve
    /// the differences at t_end).
    fn switch(&mut self, t: f64, next: &[(usize, Switch)], s: &State, gaps: &[Gap]) {
        self.piece += 1;
        self.boundaries.push(t);
        let touching_before = self.modes.iter().any(|m| *m != Mode::Free);
        let center = self.model.head_center_rel_m(s);
        let geometry = self.model.contact.as_ref().expect("a law has panels");
        let mut changes: Vec<(usize, Mode, Mode)> = Vec::new();
        for &(i, switch) in next {
            let mode = match switch {
                Switch::Feature(feature) => {
                    self.features[i] = Some(feature);
                    continue;
                }
                Switch::Law(mode) => mode,
            };
            changes.push((i, self.modes[i], mode));
            self.modes[i] = mode;
            self.features[i] = match mode {
                Mode::Free => None,
                Mode::Touching(_) => self.features[i].or(Some(geometry.panels[i].feature(center))),
            };
        }
        // A panel whose event the landing passed (its own fell within the
        // step's error of this one) switches here too: a free panel the
        // head already penetrates begins its contact.
        for (i, gap) in gaps.iter().enumerate() {
            if self.modes[i] == Mode::Free
                && gap.distance_m <= 0.0
                && next.iter().all(|(j, _)| *j != i)
            {
                let mode = Mode::Touching(Branch::Loading);
                changes.push((i, Mode::Free, mode));
                self.modes[i] = mode;
                self.features[i] = Some(geometry.panels[i].feature(center));
            }
        }
        if t > self.schedule.grid.t_end_s() {
            return;
        }
        for (i, from, to) in changes {
            match (from, to) {
                (Mode::Free, Mode::Touching(_)) => self.panel_intervals[i].push((t, None)),
                (Mode::Touching(_), Mode::Free) => {
                    if let Some(last) = self.panel_intervals[i].last_mut() {
                        last.1 = Some(t);
                    }
                }
                _ => {}
            }
        }
        let touching = self.modes.iter().any(|m| *m != Mode::Free);
        match (touching_before, touching) {
            (false, true) => {
                self.intervals.push((t, None));
                if self.contact.is_none() {
                    self.contact = Some(parry_contact_event(self.model, geometry, t, s));
                }
            }
            (true, false) => {
                if let Some(last) = self.intervals.last_mut() {
                    last.1 = Some(t);
                }
            }
            _ => {}
        }
    }

    /// The contact law's forces at a state, from the engine's state
    /// (explicit: held over the step) on each touching panel's branch, as
    /// (force, world point), and the longest step they are stable over;
    /// `None` while no panel touches. `gaps`: the gaps at that state.
    fn contact_forces(&self, s: &State, gaps: &[Gap]) -> Option<Forces> {
        let (Some(geometry), Some(law), Some(mass)) = (
            self.model.contact.as_ref(),
            self.model.contact_law.as_ref(),
            self.contact_mass_kg,
        ) else {
            return None;
        };
        // body 1's frame is the world's, shifted by x1 (the car's frame
        // itself under a pulse)
        let x = self.occupant.body1_offset_m(s);
        let mut points = Vec::new();
        let mut touching = Vec::new();
        for (i, mode) in self.modes.iter().enumerate() {
            let Mode::Touching(branch) = *mode else {
                continue;
            };
            let p = penetration_from(self.model, gaps[i], s);
            let r = response_touching(self.model, geometry, law, s, branch, p);
            touching.push((r.delta_m, law.touching_force_n(p.1, p.2, branch)));
            points.push((r.force_n, [x + r.point_m[0], r.point_m[1]]));
        }
        if points.is_empty() {
            return None;
        }
        Some(Forces {
            points,
            limit_s: explicit_step_limit(law, mass, &touching),
        })
    }

    /// Without a law: checks the head's gap after a step and locates the
    /// first contact inside the step on the gap's cubic.
    ///
    /// While the head is far from every panel parry is not asked: the head
    /// centre moves at most l2·|Δθ2| + |d|·|Δθ3| from where the gap was last
    /// computed (a chord is no longer than its arc; the centre is relative
    /// to body 1, which carries the panels), and a signed distance moves no
    /// more than the point, so that gap less the travel bounds the gap
    /// after the step from below. Above [`GAP_SKIP_FLOOR_M`] the gap after
    /// the step is positive and the step holds no crossing, as the check
    /// would have found; below, both ends are computed (the step's start
    /// again when it was skipped, the same state, the same bits), so every
    /// contact time is the one found without the bound.
    fn watch_first_contact(&mut self, before: (f64, State), after: (f64, State)) {
        let (Some(geometry), Some(last)) = (&self.model.contact, self.gap) else {
            return;
        };
        let s = &after.1;
        if self.skips_gap_check(last.distance_m, s) {
            return;
        }
        let g0 = if self.gap_is_latest {
            last
        } else {
            self.gap_queries += 1;
            parry_head_gap(self.model, geometry, &before.1)
        };
        self.gap_queries += 1;
        let g1 = parry_head_gap(self.model, geometry, &after.1);
        self.gap = Some(g1);
        self.gap_at = [s.theta2_rad, s.theta3_rad];
        self.gap_is_latest = true;
        if !(g0.distance_m > 0.0 && g1.distance_m <= 0.0) {
            return;
        }
        let t_c = self
            .gap_cubic(before, g0, after, g1)
            .root(CONTACT_ROOT_TOL_S)
            .unwrap_or(after.0);
        if t_c > self.schedule.grid.t_end_s() {
            return;
        }
        let state = interpolate_state(before, after, t_c);
        self.contact = Some(parry_contact_event(self.model, geometry, t_c, &state));
        self.gap = None; // the first contact only
    }

    /// Whether the run has ended at a contact before `t`.
    fn stopped_before(&self, t: f64) -> bool {
        self.stop_at_contact && self.contact.as_ref().is_some_and(|c| c.t_s < t)
    }

    /// The stencil of the difference at window state `i`: the states of
    /// its smooth piece around it, at most two on each side (more on one
    /// side when the other is short), never across a switch of the contact
    /// law (where the accelerations jump); `None` while the steps after it
    /// are still to come.
    fn stencil(&self, i: usize) -> Option<Indices> {
        let piece = self.pieces[i];
        // States closer than half a step to the one chosen before are
        // passed over: the short steps that land on switches and output
        // times carry a local error of their own, which a difference over
        // a short span would magnify.
        let least = 0.5 * self.schedule.h;
        let spaced = |js: &mut dyn Iterator<Item = usize>| {
            let mut last = self.window[i].0;
            let mut chosen = Indices::EMPTY;
            for j in js {
                if (self.window[j].0 - last).abs() >= least {
                    last = self.window[j].0;
                    chosen.push(j);
                }
            }
            chosen
        };
        let in_piece = (i + 1..self.window.len())
            .take_while(|&j| self.pieces[j] == piece)
            .count();
        let ended = i + 1 + in_piece < self.window.len();
        let after = spaced(&mut (i + 1..i + 1 + in_piece));
        // two spaced states after it, or its piece ended, or four steps
        // taken (so the window always holds the sample's state)
        if after.len() < 2 && !ended && in_piece < 4 {
            return None;
        }
        let right = after.len().min(2);
        // state j starts a step of this piece when the state after it does
        let before = spaced(&mut (0..i).rev().take_while(|&j| self.pieces[j + 1] == piece));
        let left = before.len().min(4 - right);
        let mut stencil: Indices = before[..left].iter().rev().copied().collect();
        stencil.push(i);
        after[..right].iter().for_each(|&j| stencil.push(j));
        Some(stencil)
    }

    /// The smooth piece the window's state at `t` is in (a state at a
    /// switch is in the piece that ends there).
    fn piece_at(&self, t: f64) -> Option<u32> {
        let i = self.window.iter().position(|w| w.0 == t)?;
        Some(self.pieces[i])
    }

    /// The sample at output time `t` (a window state, after
    /// [`sample_at`](Self::sample_at)) taken on the run's smooth piece
    /// `piece`, the one next to the piece the state at `t` is in: the
    /// polynomial through that piece's states nearest `t` (at most five,
    /// spaced as in [`stencil`](Self::stencil)), continued to `t` past the
    /// piece's end or before its start. For a sample between the runs'
    /// times of a switch, where the extrapolated motion is on one side of it
    /// and a run on the other. `None` when `t` is more than two steps from
    /// the piece's states (not the same switch as the other run's) or the
    /// piece has fewer than three.
    fn sample_on(&mut self, t: f64, piece: u32) -> Result<Option<SampleParts>, SolveError> {
        let Some(own) = self.piece_at(t) else {
            return Ok(None);
        };
        if own.abs_diff(piece) != 1 {
            return Ok(None);
        }
        let later = piece > own;
        // the states inside the piece: the steps to and from them are in
        // it (not the states at its switches, reached by the short steps
        // that land there, whose local error a slope continued past them
        // would magnify)
        let members = |run: &Self| -> Vec<usize> {
            (0..run.window.len())
                .filter(|&j| {
                    run.pieces[j] == piece && run.pieces.get(j + 1).is_none_or(|&p| p == piece)
                })
                .collect()
        };
        let least = 0.5 * self.schedule.h;
        let chosen = |run: &Self, members: &[usize]| -> Vec<usize> {
            let mut order: Vec<usize> = members.to_vec();
            if !later {
                order.reverse();
            }
            let mut chosen: Vec<usize> = Vec::new();
            for j in order {
                if chosen
                    .last()
                    .is_none_or(|&c| (run.window[j].0 - run.window[c].0).abs() >= least)
                {
                    chosen.push(j);
                }
            }
            chosen.truncate(5);
            chosen
        };
        // a later piece: step on until it has five spaced states or ended,
        // while the window keeps its first state
        let stencil = loop {
            let members = members(self);
            let stencil = chosen(self, &members);
            let ended = self.pieces.back().is_some_and(|&p| p > piece);
            if !later || stencil.len() >= 5 || ended || members.first() == Some(&0) {
                break stencil;
            }
            self.step()?;
        };
        let Some(&nearest) = stencil.first() else {
            return Ok(None);
        };
        if stencil.len() < 3 || (self.window[nearest].0 - t).abs() > 2.0 * self.dt_s {
            return Ok(None);
        }
        let points = |v: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
            stencil.iter().map(|&j| (self.window[j].0, v(j))).collect()
        };
        let y: [f64; 6] = std::array::from_fn(|k| {
            lagrange_value(&points(&|j| self.window[j].1.to_array()[k]), t)
        });
        let accelerations = self.accelerations_at(&stencil, t);
        Ok(Some((
            State::from_array(&y),
            accelerations,
            [
                lagrange_value(&points(&|j| self.works[j]), t),
                lagrange_value(&points(&|j| self.damped[j]), t),
            ],
        )))
    }

    /// The accelerations at `t`: the slopes of the generalized velocities
    /// through the window states `stencil` (one smooth piece); a prescribed
    /// a1 is the pulse's, known exactly.
    fn accelerations_at(&self, stencil: &[usize], t: f64) -> Accelerations {
        let mut times = [0.0; WINDOW];
        for (k, &j) in stencil.iter().enumerate() {
            times[k] = self.window[j].0;
        }
        let basis = SlopeBasis::new(&times[..stencil.len()], t);
        let slope = |v: fn(&State) -> f64| basis.slope(|k| v(&self.window[stencil[k]].1));
        Accelerations {
            a1_m_per_s2: match &self.occupant.pulse {
                Some(p) => p.a1_m_per_s2(t),
                None => slope(|s| s.v1_m_per_s),
            },
            eps2_rad_per_s2: slope(|s| s.omega2_rad_per_s),
            eps3_rad_per_s2: slope(|s| s.omega3_rad_per_s),
        }
    }

    /// State, accelerations, (under a pulse) the prescribed motion's work
    /// and the dampers' dissipation at output time `t`; `None` when the run
    /// stopped at a contact before it.
    fn sample_at(&mut self, t: f64) -> Result<Option<SampleParts>, SolveError> {
        // Step until `t` is in the window with the neighbours its difference
        // needs: two steps after it, or the end of its smooth piece.
        let (i, stencil) = loop {
            if self.stopped_before(t) {
                return Ok(None);
            }
            let found = self.window.iter().position(|w| w.0 == t);
            if let Some(i) = found
                && let Some(stencil) = self.stencil(i)
            {
                break (i, stencil);
            }
            self.step()?;
        };
        let accelerations = self.accelerations_at(&stencil, t);
        Ok(Some((
            self.window[i].1,
            accelerations,
            [self.works[i], self.damped[i]],
        )))
    }
}

/// The Rapier solver: one run, or two combined by Richardson extrapolation.
///
/// **When the pair parts.** The combination 2·y(dt/2) − y(dt) is a motion
/// only while the two runs follow one (their difference is then the fine
/// run's first-order error). A chaotic motion (the paper's double pendulum
/// run on past about 1.2 s) amplifies that difference until the runs follow
/// two motions and the combination is none (it created energy there). At
/// the first sample where the runs are more than
/// [`RICHARDSON_SPREAD_RAD`](super::guard::RICHARDSON_SPREAD_RAD) apart in
/// θ2 or θ3 the solver stops extrapolating for the rest of the run and goes
/// on with the run at dt/2 alone: that sample and every later one are that
/// run's (its state, its accelerations, its pulse work), so the history
/// continues the fine run's motion. At that sample the angles jump, from
/// where the extrapolation would have put them to the fine run's, by the
/// runs' difference there (just over the threshold: it grows by about e per
/// 0.1 s on the paper's scenario, so by well under 1 % per 1 ms sample);
/// the accuracy drops from the extrapolation's to the fine run's (first
/// order). [`Solver::richardson_stop`] tells when, and the guard judges the
/// fine run from then on by one run's bound at its step, against its own
/// energy record from t = 0. Until that sample nothing differs from a run
/// where the pair never parts.
pub struct EngineSolver<'m> {
    model: &'m Model,
    run: EngineRun<'m>,
    /// With `richardson`: the run at dt/2; the sample is 2·y(dt/2) − y(dt)
    /// until the runs part, then the run at dt/2 alone.
    half: Option<EngineRun<'m>>,
    /// The contact reported: the run's, or with `richardson` the
    /// extrapolation of both runs' contacts.
    contact: Option<ContactEvent>,
    /// With `richardson`: max |θ(dt/2) − θ(dt)| of θ2, θ3 so far, while
    /// the samples extrapolate.
    spread_rad: Option<f64>,
    /// With `richardson`, while the samples extrapolate: the energy record
    /// of the run at dt/2 alone.
    fine_record: Option<EnergyRecord>,
    /// With `richardson`, once the runs parted.
    parted: Option<Parted>,
    /// The Rapier substeps per step (`engine.substeps`).
    substeps: u32,
}

/// What the engine keeps of its Richardson pair once it stopped
/// extrapolating.
struct Parted {
    stop: RichardsonStop,
    /// The first contact, when both runs had seen it before they parted
    /// (extrapolated); otherwise the fine run's is reported.
    contact: Option<ContactEvent>,
    /// The contacts' onsets and releases extrapolated up to the parting
    /// (a release still to come is the fine run's), on any panel and per
    /// panel.
    intervals: Vec<(f64, Option<f64>)>,
    panel_intervals: Vec<Vec<(f64, Option<f64>)>>,
}

impl<'m> EngineSolver<'m> {
    /// The engine solver of `model` with these settings, sampling on `grid`; with
    /// `stop_at_contact` it stops at the head's first contact with a panel.
    pub fn new(
        model: &'m Model,
        settings: &EngineSettings,
        grid: OutputGrid,
        stop_at_contact: bool,
    ) -> Self {
        EngineSolver {
            model,
            run: EngineRun::new(model, settings, 1, grid, stop_at_contact),
            half: settings
                .richardson
                .then(|| EngineRun::new(model, settings, 2, grid, stop_at_contact)),
            contact: None,
            spread_rad: None,
            fine_record: None,
            parted: None,
            substeps: settings.substeps,
        }
    }

    /// The same solver with parry asked at every step's end (the bound of
    /// [`EngineRun::watch_first_contact`] off).
    #[cfg(test)]
    fn without_gap_skip(mut self) -> Self {
        self.run.gap_skip_floor_m = f64::INFINITY;
        if let Some(half) = &mut self.half {
            half.gap_skip_floor_m = f64::INFINITY;
        }
        self
    }

    /// With `richardson`: the largest difference of the runs at dt and
    /// dt/2 in θ2, θ3 over the samples that extrapolated \[rad\] (`None`
    /// for one run).
    pub fn richardson_spread_rad(&self) -> Option<f64> {
        self.spread_rad
    }
}

/// [`extrapolate_intervals`] panel by panel.
fn extrapolate_panel_intervals(
    coarse: &[Vec<(f64, Option<f64>)>],
    fine: &[Vec<(f64, Option<f64>)>],
) -> Vec<Vec<(f64, Option<f64>)>> {
    coarse
        .iter()
        .zip(fine)
        .map(|(c, f)| extrapolate_intervals(c, f))
        .collect()
}

/// Each onset and release seen by both runs, extrapolated like the states
/// (the runs saw the same contacts: checked at every sample).
fn extrapolate_intervals(
    coarse: &[(f64, Option<f64>)],
    fine: &[(f64, Option<f64>)],
) -> Vec<(f64, Option<f64>)> {
    coarse
        .iter()
        .zip(fine)
        .map(|(c, f)| {
            (
                extrapolate(c.0, f.0),
                c.1.zip(f.1).map(|(c, f)| extrapolate(c, f)),
            )
        })
        .collect()
}

/// After the runs parted: the intervals extrapolated up to then, a
/// release still to come and every later contact the fine run's.
fn continue_intervals(
    frozen: &[(f64, Option<f64>)],
    fine: &[(f64, Option<f64>)],
) -> Vec<(f64, Option<f64>)> {
    fine.iter()
        .enumerate()
        .map(|(i, f)| match frozen.get(i) {
            Some(c) => (c.0, c.1.or(f.1)),
            None => *f,
        })
        .collect()
}

/// The smooth piece the extrapolated motion is in at `t`: how many of the
/// switches both runs have seen (their times `coarse` and `fine`, in
/// order) extrapolate to before `t` (a sample at a switch is in the piece
/// that ends there, as in each run).
fn extrapolated_piece(coarse: &[f64], fine: &[f64], t: f64) -> u32 {
    let n = coarse
        .iter()
        .zip(fine)
        .filter(|&(&c, &f)| extrapolate(c, f) < t)
        .count();
    u32::try_from(n).unwrap_or(u32::MAX)
}

fn extrapolate(coarse: f64, fine: f64) -> f64 {
    2.0 * fine - coarse
}

fn extrapolate_pair(coarse: [f64; 2], fine: [f64; 2]) -> [f64; 2] {
    [
        extrapolate(coarse[0], fine[0]),
        extrapolate(coarse[1], fine[1]),
    ]
}

/// Richardson extrapolation of a contact seen by the runs at dt and dt/2
/// (the contact time and state are smooth in the step before the impact).
fn extrapolate_contact(coarse: &ContactEvent, fine: &ContactEvent) -> ContactEvent {
    let velocity = extrapolate_pair(
        coarse.head_velocity_rel_m_per_s,
        fine.head_velocity_rel_m_per_s,
    );
    let n = extrapolate_pair(coarse.normal, fine.normal);
    let norm = n[0].hypot(n[1]);
    let normal = [n[0] / norm, n[1] / norm];
    ContactEvent {
        panel: fine.panel.clone(),
        t_s: extrapolate(coarse.t_s, fine.t_s),
        head_center_rel_m: extrapolate_pair(coarse.head_center_rel_m, fine.head_center_rel_m),
        head_velocity_rel_m_per_s: velocity,
        head_speed_rel_m_per_s: velocity[0].hypot(velocity[1]),
        closing_speed_m_per_s: -(normal[0] * velocity[0] + normal[1] * velocity[1]),
        contact_point_m: extrapolate_pair(coarse.contact_point_m, fine.contact_point_m),
        normal,
        theta2_rad: extrapolate(coarse.theta2_rad, fine.theta2_rad),
        theta3_rad: extrapolate(coarse.theta3_rad, fine.theta3_rad),
    }
}

impl Solver for EngineSolver<'_> {
    fn kind(&self) -> SolverKind {
        SolverKind::Engine
    }

    fn contact(&self) -> Option<&ContactEvent> {
        self.contact.as_ref()
    }

    fn richardson_stop(&self) -> Option<&RichardsonStop> {
        self.parted.as_ref().map(|p| &p.stop)
    }

    fn contact_intervals(&self) -> Vec<(f64, Option<f64>)> {
        let Some(half) = &self.half else {
            return self.run.intervals.clone();
        };
        match &self.parted {
            Some(p) => continue_intervals(&p.intervals, &half.intervals),
            None => extrapolate_intervals(&self.run.intervals, &half.intervals),
        }
    }

    fn panel_contact_intervals(&self) -> Vec<Vec<(f64, Option<f64>)>> {
        let Some(half) = &self.half else {
            return self.run.panel_intervals.clone();
        };
        match &self.parted {
            Some(p) => p
                .panel_intervals
                .iter()
                .zip(&half.panel_intervals)
                .map(|(frozen, fine)| continue_intervals(frozen, fine))
                .collect(),
            None => extrapolate_panel_intervals(&self.run.panel_intervals, &half.panel_intervals),
        }
    }

    /// Both runs' substeps, with `richardson`.
    fn contact_substeps(&self) -> u64 {
        self.run.substeps + self.half.as_ref().map_or(0, |h| h.substeps)
    }

    fn advance_to(&mut self, t_s: f64) -> Result<Option<Sample>, SolveError> {
        if let (Some(half), Some(parted)) = (&mut self.half, &self.parted) {
            // the run at dt/2 alone, after the sample where the pair parted
            // (the run at dt is no longer stepped)
            let fine = half.sample_at(t_s)?;
            self.contact = parted.contact.clone().or_else(|| half.contact.clone());
            return Ok(fine.map(|(state, acc, [work, damped])| {
                Sample::new(self.model, t_s, state, acc)
                    .with_pulse_work(work)
                    .with_damped(damped)
            }));
        }
        let coarse = self.run.sample_at(t_s)?;
        let Some(half) = &mut self.half else {
            self.contact = self.run.contact.clone();
            return Ok(coarse.map(|(state, acc, [work, damped])| {
                Sample::new(self.model, t_s, state, acc)
                    .with_pulse_work(work)
                    .with_damped(damped)
            }));
        };
        let fine = half.sample_at(t_s)?;
        // Each switch of the law must be in both runs, a few steps apart (by
        // the first-order error of their times); a contact one run sees and
        // the other misses (a graze) cannot be extrapolated. A switch one
        // run has passed well before `t_s` must be in the other.
        // Judged on the contacts with any panel and on each panel's.
        let settled = t_s - (100.0 * self.run.dt_s).max(1e-3);
        let pairs = std::iter::once((&self.run.intervals, &half.intervals))
            .chain(self.run.panel_intervals.iter().zip(&half.panel_intervals));
        for (of_coarse, of_fine) in pairs {
            let (n_coarse, n_fine) = (
                switch_times(of_coarse).count(),
                switch_times(of_fine).count(),
            );
            let longer = if n_coarse <= n_fine {
                of_fine
            } else {
                of_coarse
            };
            if switch_times(longer)
                .skip(n_coarse.min(n_fine))
                .any(|t| t <= settled)
            {
                return Err(SolveError::RichardsonMismatch {
                    t_s,
                    dt_s: self.run.dt_s,
                    coarse: n_coarse,
                    fine: n_fine,
                });
            }
        }
        self.contact = match (&self.run.contact, &half.contact) {
            (Some(c), Some(f)) if c.panel == f.panel => Some(extrapolate_contact(c, f)),
            (c, f) => f.clone().or_else(|| c.clone()),
        };
        // Near a switch of the law the runs' samples must be on the smooth
        // piece the extrapolated motion is in at t_s, which need not be
        // theirs: the runs switch a first-order error apart, and a sample
        // between a run's switch and the extrapolated one would combine the
        // accelerations of two pieces (across the jump the switch makes).
        let piece = extrapolated_piece(&self.run.boundaries, &half.boundaries, t_s);
        let coarse = match coarse {
            Some(c) if self.run.piece_at(t_s) != Some(piece) => {
                self.run.sample_on(t_s, piece)?.or(Some(c))
            }
            c => c,
        };
        let fine = match fine {
            Some(f) if half.piece_at(t_s) != Some(piece) => half.sample_on(t_s, piece)?.or(Some(f)),
            f => f,
        };
        let (Some((s1, a1, [w1, d1])), Some((s2, a2, [w2, d2]))) = (coarse, fine) else {
            return Ok(None);
        };
        let (y1, y2) = (s1.to_array(), s2.to_array());
        let spread = (y2[1] - y1[1]).abs().max((y2[2] - y1[2]).abs());
        // the fine run's own energy balance, for the guard once it runs alone
        let derived = self.model.derived(&s2);
        let balance = derived.energy_j + d2 - w2;
        let record = match self.fine_record {
            Some(r) => r.push(t_s, balance, derived.penetration_m),
            None => EnergyRecord::new(t_s, balance, derived.penetration_m),
        };
        self.fine_record = Some(record);
        if spread > super::guard::RICHARDSON_SPREAD_RAD {
            // The runs follow two motions: no more extrapolation. This
            // sample and every later one are the run at dt/2's, which must
            // represent the springs over the rest of the run as one run.
            let t_end_s = half.schedule.grid.t_end_s();
            let (omega, keys) = super::limits::highest_spring_frequency(self.model);
            let substeps = f64::from(self.substeps);
            let x = omega * omega * half.dt_s / substeps * (t_end_s - t_s);
            let x_max = super::limits::engine_max_spring_x(false);
            if x.is_nan() || x > x_max {
                return Err(SolveError::RichardsonFineRunSpring {
                    t_s,
                    dt_s: self.run.dt_s,
                    spread_rad: spread,
                    keys,
                    omega,
                    t_end_s,
                    x,
                    max_dt_s: 2.0 * x_max * substeps / (omega * omega * t_end_s),
                    max_t_end_s: t_s + x_max * substeps / (omega * omega * half.dt_s),
                });
            }
            let both = matches!(
                (&self.run.contact, &half.contact),
                (Some(c), Some(f)) if c.panel == f.panel
            );
            self.parted = Some(Parted {
                stop: RichardsonStop {
                    t_s,
                    spread_rad: spread,
                    dt_s: self.run.dt_s,
                    fine_dt_s: half.dt_s,
                    fine: record,
                },
                contact: self.contact.clone().filter(|_| both),
                intervals: extrapolate_intervals(&self.run.intervals, &half.intervals),
                panel_intervals: extrapolate_panel_intervals(
                    &self.run.panel_intervals,
                    &half.panel_intervals,
                ),
            });
            if !both {
                self.contact = half.contact.clone();
            }
            return Ok(Some(
                Sample::new(self.model, t_s, s2, a2)
                    .with_pulse_work(w2)
                    .with_damped(d2),
            ));
        }
        self.spread_rad = Some(self.spread_rad.unwrap_or(0.0).max(spread));
        let state = State::from_array(&std::array::from_fn(|i| extrapolate(y1[i], y2[i])));
        let acc = Accelerations {
            a1_m_per_s2: extrapolate(a1.a1_m_per_s2, a2.a1_m_per_s2),
            eps2_rad_per_s2: extrapolate(a1.eps2_rad_per_s2, a2.eps2_rad_per_s2),
            eps3_rad_per_s2: extrapolate(a1.eps3_rad_per_s2, a2.eps3_rad_per_s2),
        };
        Ok(Some(
            Sample::new(self.model, t_s, state, acc)
                .with_pulse_work(extrapolate(w1, w2))
                .with_damped(extrapolate(d1, d2)),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contact forces set on the bodies are cleared by the next call
    /// without any (a contact that ends leaves no force or moment behind);
    /// a call without any while none are set leaves the bodies untouched,
    /// and the occupant steps to the same bits as one whose bodies are
    /// taken (and so marked modified) and cleared at every step.
    #[test]
    fn regress_contact_forces_clear_and_untouched_bodies_step_alike() {
        let model = Model::from_scenario(&crate::Scenario::built_in());
        let mut occupant = RapierOccupant::new(&model, 4);
        let (b1, [_, b3]) = occupant.bodies;
        let b1 = b1.expect("body 1 is free in the paper's scenario");
        occupant.set_contact_forces(&[([-300.0, 40.0], [0.6, 0.9])]);
        let bodies = &occupant.world.bodies;
        assert_eq!(bodies[b3].user_force(), Vector::new(-300.0, 40.0));
        assert_eq!(bodies[b1].user_force(), Vector::new(300.0, -40.0));
        assert_ne!(bodies[b3].user_torque(), 0.0);
        for _ in 0..2 {
            occupant.set_contact_forces(&[]);
            let bodies = &occupant.world.bodies;
            for b in [b1, b3] {
                assert_eq!(bodies[b].user_force(), Vector::ZERO);
                assert_eq!(bodies[b].user_torque(), 0.0);
            }
        }
        let mut skipped = RapierOccupant::new(&model, 4);
        let mut touched = RapierOccupant::new(&model, 4);
        let h = 1e-4;
        for k in 0..300 {
            let t0 = k as f64 * h;
            skipped.set_contact_forces(&[]);
            for b in [b1, b3] {
                touched.world.bodies[b].reset_forces(false);
                touched.world.bodies[b].reset_torques(false);
            }
            skipped.step(t0, h);
            touched.step(t0, h);
            let (a, b) = (skipped.state(t0 + h), touched.state(t0 + h));
            assert_eq!(
                a.to_array().map(f64::to_bits),
                b.to_array().map(f64::to_bits),
                "step {k}"
            );
        }
    }

    /// The paper's model with its panel moved by `dx` along x.
    fn model_with_panel_at(dx: f64) -> Model {
        Model::from_scenario(&crate::Scenario::built_in()).with_first_panel_moved(dx)
    }

    /// The engine at the paper's defaults to 0.1 s: its first contact and
    /// its samples.
    fn engine_run(solver: EngineSolver<'_>) -> (Option<ContactEvent>, Vec<Sample>, u64) {
        let mut solver = solver;
        let grid = crate::Scenario::built_in().simulation.grid();
        let samples: Vec<Sample> = grid
            .times()
            .map(|t| solver.advance_to(t).unwrap().unwrap())
            .collect();
        let queries = solver.run.gap_queries + solver.half.as_ref().map_or(0, |h| h.gap_queries);
        (solver.contact().cloned(), samples, queries)
    }

    /// Without a law the engine asks parry for the gap only where its bound
    /// cannot prove the head clear: the first contact, and every sample,
    /// are those of a run that asks at every step's end, to the bit, with
    /// the panel far, hit, and placed so the least gap at the outputs is
    /// ±1e-6 and ±1e-9 m (a graze).
    #[test]
    fn val_the_engines_gap_bound_changes_no_contact() {
        let scenario = crate::Scenario::built_in();
        let far = model_with_panel_at(10.0);
        let (none, samples, _) = engine_run(EngineSolver::new(
            &far,
            &scenario.engine,
            scenario.simulation.grid(),
            false,
        ));
        assert!(none.is_none());
        // without a law the motion does not depend on the panel
        let least = |model: &Model| {
            let geometry = model.contact.as_ref().unwrap();
            samples
                .iter()
                .map(|s| {
                    geometry
                        .nearest(model.head_center_rel_m(&s.state))
                        .distance_m
                })
                .fold(f64::INFINITY, f64::min)
        };
        let mut placements = vec![0.0, 10.0];
        for offset in [-1e-6, -1e-9, 1e-9, 1e-6] {
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if least(&model_with_panel_at(mid)) < offset {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            placements.push(hi);
        }
        for dx in placements {
            let model = model_with_panel_at(dx);
            let solver =
                || EngineSolver::new(&model, &scenario.engine, scenario.simulation.grid(), false);
            let (with, with_samples, asked) = engine_run(solver());
            let (without, without_samples, every) = engine_run(solver().without_gap_skip());
            assert_eq!(with, without, "the first contact, panel moved by {dx} m");
            assert!(
                with_samples == without_samples,
                "the samples, panel moved by {dx} m"
            );
            // the bound did skip: parry was asked at fewer step ends
            assert!(
                asked < every,
                "{asked} of {every} gaps asked, panel moved by {dx} m"
            );
            if dx == 0.0 {
                assert!(with.is_some(), "the paper's panel is hit");
            }
        }
    }

    /// Under the `[contact]` law the same bound skips parry while every
    /// panel is free: the contact, its intervals and every sample (through
    /// the impact, its release and after) are those of a run that asks at
    /// every step's end, to the bit, with `paper_impact`'s panel where it
    /// is, moved 5 mm either way, and out of reach.
    #[test]
    fn val_the_engines_gap_bound_changes_no_impact() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_impact.toml");
        let scenario = crate::Scenario::load(&path).unwrap();
        for dx in [0.0, 0.005, -0.005, 10.0] {
            let model = Model::from_scenario(&scenario).with_first_panel_moved(dx);
            let grid = scenario
                .simulation
                .grid()
                .refined(scenario.simulation.samples_per_output(true));
            let run = |solver: EngineSolver<'_>| {
                let mut solver = solver;
                let samples: Vec<Sample> = grid
                    .times()
                    .map(|t| solver.advance_to(t).unwrap().unwrap())
                    .collect();
                let queries =
                    solver.run.gap_queries + solver.half.as_ref().map_or(0, |h| h.gap_queries);
                let contact = solver.contact().cloned();
                (contact, solver.contact_intervals(), samples, queries)
            };
            let solver = || EngineSolver::new(&model, &scenario.engine, grid, false);
            let (c1, i1, s1, asked) = run(solver());
            let (c2, i2, s2, every) = run(solver().without_gap_skip());
            assert_eq!(c1, c2, "the contact, panel moved by {dx} m");
            assert_eq!(i1, i2, "the contact intervals, panel moved by {dx} m");
            assert!(s1 == s2, "the samples, panel moved by {dx} m");
            assert!(
                asked < every,
                "{asked} of {every} asked, panel moved by {dx} m"
            );
            assert_eq!(c1.is_some(), dx < 1.0, "panel moved by {dx} m");
        }
    }

    #[test]
    fn joint_coordinates_convert_both_ways() {
        let q = to_joints(0.3, 0.7, -0.2);
        assert_eq!(q[..2], [0.3, -0.7]);
        assert!((q[2] - 0.9).abs() < 1e-15, "neck: −(θ3 − θ2)");
        let back = to_model(q);
        assert!((back[1] - 0.7).abs() < 1e-15 && (back[2] + 0.2).abs() < 1e-15);
    }

    #[test]
    fn rigid_body_poses_follow_the_models_kinematics() {
        // Bodies placed by Rapier's forward kinematics from the joint
        // coordinates sit where the model's formulas put the CGs: the
        // anchors, lengths and sign conventions of the chain are right.
        let mut scenario = crate::Scenario::built_in();
        scenario.initial.theta2_rad = 0.4;
        scenario.initial.theta3_rad = -0.3;
        scenario.initial.omega3_rad_per_s = 5.0;
        let model = Model::from_scenario(&scenario);
        let mut occupant = RapierOccupant::new(&model, 4);
        for k in 0..2000 {
            occupant.step(k as f64 * 1e-5, 1e-5);
        }
        let s = occupant.state(0.02);
        let (b1, [b2, b3]) = occupant.bodies;
        let handles = [b1.expect("body 1 is free"), b2, b3];
        let body = |i: usize| occupant.world.bodies[handles[i]].translation();
        let [b1, b2, b3] = [body(0), body(1), body(2)];
        let neck = model.head_point_rel_m(&s, 0.0);
        let d2 = model.torso.cg_from_joint_m();
        let (sin2, cos2) = s.theta2_rad.sin_cos();
        let cg3 = model.head_point_rel_m(&s, model.head.cg_from_joint_m());
        let tol = 1e-12;
        assert!(
            (b1.x - s.x1_m).abs() < tol && b1.y.abs() < tol,
            "body 1 at x1"
        );
        assert!((b2.x - b1.x - d2 * sin2).abs() < tol && (b2.y - d2 * cos2).abs() < tol);
        assert!((b3.x - b1.x - cg3[0]).abs() < tol && (b3.y - cg3[1]).abs() < tol);
        assert!(
            (neck[0] - model.torso.length_m * sin2).abs() < tol,
            "neck at l2 along body 2"
        );
        let angle3 = occupant.world.bodies[handles[2]].rotation().angle();
        assert!((angle3 + s.theta3_rad).abs() < tol, "engine angle = −θ3");
    }

    #[test]
    fn contacts_after_the_pair_parted_are_the_fine_runs() {
        // at the parting: a finished contact seen by both, and one still
        // open in both (extrapolated onset), the fine run's release later
        let coarse = [(0.010, Some(0.020)), (0.050, None)];
        let fine = [(0.011, Some(0.021)), (0.051, None)];
        let frozen = extrapolate_intervals(&coarse, &fine);
        assert!((frozen[0].0 - 0.012).abs() < 1e-15);
        assert!((frozen[0].1.unwrap() - 0.022).abs() < 1e-15);
        assert_eq!(frozen[1].1, None);
        // then the fine run releases the second and touches a third time
        let later = [(0.011, Some(0.021)), (0.051, Some(0.060)), (0.09, None)];
        let merged = continue_intervals(&frozen, &later);
        assert_eq!(merged.len(), 3);
        assert_eq!(merged[0], frozen[0]);
        assert_eq!(merged[1], (frozen[1].0, Some(0.060)));
        assert_eq!(merged[2], (0.09, None));
    }

    #[test]
    fn lagrange_slope_is_exact_for_polynomials_of_its_degree() {
        let f = |t: f64| 3.0 * t * t - 2.0 * t + 1.0;
        let d = |t: f64| 6.0 * t - 2.0;
        let p = [0.1, 0.13, 0.2].map(|t| (t, f(t)));
        for t in [0.1, 0.13, 0.2] {
            assert!((lagrange_slope(&p, t) - d(t)).abs() < 1e-12);
        }
        // a quartic on five uneven points, at a node and between nodes
        let f = |t: f64| t.powi(4) - 2.0 * t.powi(3) + t;
        let d = |t: f64| 4.0 * t.powi(3) - 6.0 * t * t + 1.0;
        let p = [0.0, 0.1, 0.25, 0.3, 0.5].map(|t| (t, f(t)));
        for t in [0.1, 0.25, 0.4] {
            assert!((lagrange_slope(&p, t) - d(t)).abs() < 1e-12, "{t}");
        }
    }

    #[test]
    fn lagrange_value_is_exact_for_polynomials_of_its_degree() {
        // a quartic on five uneven points: at a node, between nodes, and
        // continued past the last (as a piece is, to a sample past its end)
        let f = |t: f64| t.powi(4) - 2.0 * t.powi(3) + t;
        let p = [0.0, 0.1, 0.25, 0.3, 0.5].map(|t| (t, f(t)));
        for t in [0.1, 0.4, 0.53] {
            assert!((lagrange_value(&p, t) - f(t)).abs() < 1e-12, "{t}");
        }
    }

    #[test]
    fn schedule_lands_on_every_output_time_and_runs_past_the_end() {
        let grid = OutputGrid::new(0.0025, 1e-3);
        let mut s = Schedule::new(grid, 3e-4, 1, 1e-9);
        let times: Vec<f64> = (0..12).map(|_| s.next().1).collect();
        // 1e-3 in 4 steps of 2.5e-4; the last 0.5e-3 in 2 steps; then beyond.
        assert_eq!(times[3], 1e-3);
        assert_eq!(times[7], 2e-3);
        assert_eq!(times[9], 0.0025);
        assert!(times[10] > 0.0025 && times[11] > times[10]);
    }

    #[test]
    fn a_restart_at_a_switch_keeps_the_step_and_lands_on_the_output_time() {
        // 1e-3 s intervals in 4 steps of 2.5e-4; a switch at 0.3e-3
        let grid = OutputGrid::new(0.003, 1e-3);
        let mut s = Schedule::new(grid, 2.5e-4, 1, 1e-6);
        let k = s.interval();
        assert_eq!(s.next(), (2.5e-4, 2.5e-4));
        s.restart(k, 3e-4);
        let steps: Vec<(f64, f64)> = (0..4).map(|_| s.next()).collect();
        // 3e-4 → 5.5e-4 → 8e-4 → 1e-3 (the last shortened), then on as before
        for (h, _) in &steps[..2] {
            assert!((h - 2.5e-4).abs() < 1e-18, "{steps:?}");
        }
        assert_eq!(steps[2].1, 1e-3);
        assert!((steps[2].0 - 2e-4).abs() < 1e-15);
        assert!((steps[3].0 - 2.5e-4).abs() < 1e-15);
        // a last piece shorter than the least step joins the step before
        let mut s = Schedule::new(grid, 2.5e-4, 1, 1e-5);
        s.restart(0, 2.5e-4 - 5e-6);
        let steps: Vec<(f64, f64)> = (0..4).map(|_| s.next()).collect();
        assert_eq!(steps[2].1, 1e-3, "{steps:?}");
        assert!(steps.iter().all(|(h, _)| *h >= 1e-5));
        // the fine run of a Richardson pair halves every step of the coarse
        let mut fine = Schedule::new(OutputGrid::new(0.003, 1e-3), 3e-4, 2, 1e-6);
        let coarse_steps = crate::solver::ode::steps_between(0.0, 1e-3, 3e-4);
        let fine_times: Vec<f64> = (0..2 * coarse_steps).map(|_| fine.next().1).collect();
        assert_eq!(fine_times.len(), 8);
        assert_eq!(fine_times[7], 1e-3);
    }

    #[test]
    fn switches_inside_a_step_are_found_on_the_gaps_cubic() {
        // g(t) = 1e-3 − 2·t + 40·t² on [0, 1e-3]: it closes, touches at
        // t = 5e-4 + …, and its rate turns at t = 0.025 (not in the step)
        let g = |t: f64| 1e-3 - 2.0 * t + 40.0 * t * t;
        let dg = |t: f64| -2.0 + 80.0 * t;
        let cubic = |t0: f64, t1: f64| Hermite {
            t0,
            t1,
            y0: g(t0),
            y1: g(t1),
            d0: dg(t0),
            d1: dg(t1),
        };
        let (t, next) = switch_in(Mode::Free, &cubic(0.0, 1e-3)).expect("onset");
        let exact = (2.0 - (4.0f64 - 0.16).sqrt()) / 80.0;
        assert!((t - exact).abs() < 1e-12, "{t} vs {exact}");
        assert_eq!(next, Mode::Touching(Branch::Loading));
        // loading turns to unloading where ġ = 0: t = 0.025
        let (t, next) = switch_in(Mode::Touching(Branch::Loading), &cubic(0.02, 0.03)).unwrap();
        assert!((t - 0.025).abs() < 1e-12, "{t}");
        assert_eq!(next, Mode::Touching(Branch::Unloading));
        // no switch in a step where the mode's event keeps its sign
        assert_eq!(
            switch_in(Mode::Touching(Branch::Loading), &cubic(0.0, 1e-3)),
            None
        );
    }
}
