//! The compliant head-to-panel contact law, the same in both solvers:
//!
//! F_n = k·δ^e + c·δ̇ while loading (δ̇ > 0), F_n = u·k·δ^e while unloading,
//! never tensile; friction F_t = −μ·F_n·tanh(v_t / v_reg) at the contact
//! point (Coulomb, regularized). δ is the penetration (−gap), δ̇ its rate
//! (−n·v of the head centre), v_t the slip of body 3's material point at the
//! contact point along the tangent.
//!
//! The force acts on body 3 at the contact point and, through the panel, the
//! opposite on body 1: as generalized forces Q = Jᵀ·F with J the contact
//! point's Jacobian relative to body 1. The pair's x1 terms cancel (the
//! penetration depends on θ2 and θ3 only), so Q acts on θ2 and θ3.

pub use crate::scenario::ContactLaw;

use super::{ContactGeometry, Gap};
use crate::model::{HeadKinematics, Model, State, Trig};

/// Slip speed over which friction reaches 76 % (tanh 1) of μ·F_n \[m/s\]: a
/// regularization far below the head's sliding speeds (metres per second).
pub const FRICTION_SLIP_M_PER_S: f64 = 0.01;

/// Loading while the penetration grows, unloading while it shrinks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Branch {
    /// The penetration grows.
    Loading,
    /// The penetration shrinks.
    Unloading,
}

/// Whether the head is free or on a branch of the law. Both solvers switch
/// it at the law's events, located in time: onset (free → loading), the
/// turn (δ̇ = 0: loading → unloading), reloading (unloading → loading) and
/// release (δ = 0: unloading → free).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// No contact: the head touches no panel.
    Free,
    /// In contact, on that branch of the law.
    Touching(Branch),
}

impl Mode {
    /// The mode after this one's event; `released` tells, while unloading,
    /// whether δ reached 0 (the release) rather than δ̇ (reloading).
    pub fn after_event(self, released: bool) -> Mode {
        match self {
            Mode::Free => Mode::Touching(Branch::Loading),
            Mode::Touching(Branch::Loading) => Mode::Touching(Branch::Unloading),
            Mode::Touching(Branch::Unloading) if released => Mode::Free,
            Mode::Touching(Branch::Unloading) => Mode::Touching(Branch::Loading),
        }
    }
}

impl ContactLaw {
    /// The normal force for a penetration and its rate on a branch.
    pub fn normal_force_n(&self, delta_m: f64, delta_rate_m_per_s: f64, branch: Branch) -> f64 {
        if delta_m <= 0.0 {
            return 0.0;
        }
        self.touching_force_n(delta_m, delta_rate_m_per_s, branch)
    }

    /// The normal force while the law's mode says the head is touching: as
    /// [`normal_force_n`](Self::normal_force_n), but a penetration at or
    /// below 0 counts as 0 rather than as no contact. A solver lands on the
    /// onset only to within its resolution, just outside as often as just
    /// inside, and the damping term c·δ̇ acts from the onset on: dropping it
    /// for the step after a landing just outside lost an impulse c·δ̇·dt.
    pub fn touching_force_n(&self, delta_m: f64, delta_rate_m_per_s: f64, branch: Branch) -> f64 {
        let delta_m = delta_m.max(0.0);
        let elastic = self.stiffness_n_per_m * delta_m.powf(self.exponent);
        let f = match branch {
            Branch::Loading => elastic + self.damping_n_s_per_m * delta_rate_m_per_s.max(0.0),
            Branch::Unloading => self.unloading * elastic,
        };
        f.max(0.0)
    }

    /// The energy stored elastically at a penetration (loading curve):
    /// k·δ^(e+1)/(e+1).
    pub fn potential_j(&self, delta_m: f64) -> f64 {
        if delta_m <= 0.0 {
            0.0
        } else {
            self.stiffness_n_per_m * delta_m.powf(self.exponent + 1.0) / (self.exponent + 1.0)
        }
    }
}

/// The contact at one state: what both solvers need of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    /// The signed gap to the panel.
    pub gap: Gap,
    /// Penetration δ ≥ 0 \[m\] and its rate δ̇ \[m/s\].
    pub delta_m: f64,
    /// δ̇, the penetration's rate \[m/s\].
    pub delta_rate_m_per_s: f64,
    /// The force on the head \[N\], in body 1's axes (the world's).
    pub force_n: [f64; 2],
    /// Where it acts: the contact point on the head's surface, relative to
    /// the hip \[m\].
    pub point_m: [f64; 2],
    /// Generalized forces on (x1, θ2, θ3).
    pub generalized: [f64; 3],
}

/// The penetration and its rate (geometry only).
pub fn penetration(model: &Model, geometry: &ContactGeometry, s: &State) -> (Gap, f64, f64) {
    penetration_from(model, super::head_gap(model, geometry, s), s)
}

/// [`penetration`] from the gap already queried at that state.
pub fn penetration_from(model: &Model, gap: Gap, s: &State) -> (Gap, f64, f64) {
    let rate = -gap.rate_m_per_s(model.head_center_velocity_rel_m_per_s(s));
    (gap, (-gap.distance_m).max(0.0), rate)
}

/// The penetration of panel `i` and its rate (geometry only).
pub fn panel_penetration(
    model: &Model,
    geometry: &ContactGeometry,
    i: usize,
    s: &State,
) -> (Gap, f64, f64) {
    penetration_from(model, geometry.gap_to(i, model.head_center_rel_m(s)), s)
}

/// [`panel_penetration`] from the head's kinematics at the state.
pub(crate) fn panel_penetration_with(
    geometry: &ContactGeometry,
    i: usize,
    k: &HeadKinematics,
) -> (Gap, f64, f64) {
    let gap = geometry.gap_to(i, k.center);
    let rate = -gap.rate_m_per_s(k.velocity);
    (gap, (-gap.distance_m).max(0.0), rate)
}

/// One panel's contact at a state, on the branch its penetration rate
/// gives: what a sample reports of it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PanelContact {
    /// Penetration δ ≥ 0 \[m\].
    pub delta_m: f64,
    /// The panel's force on the head \[N\], body 1's axes.
    pub force_n: [f64; 2],
}

/// Every panel's contact at a state, in panel order (each panel pushes
/// with its own law: the forces add).
pub fn panel_contacts(
    model: &Model,
    geometry: &ContactGeometry,
    law: &ContactLaw,
    s: &State,
) -> Vec<PanelContact> {
    (0..geometry.panels.len())
        .map(|i| {
            let p = panel_penetration(model, geometry, i, s);
            PanelContact {
                delta_m: p.1,
                force_n: response_by_rate(model, geometry, law, s, p)
                    .map_or([0.0; 2], |r| r.force_n),
            }
        })
        .collect()
}

/// The force on the branch the penetration rate gives (loading while δ̇ > 0):
/// what a sample reports, and what the engine applies, having no events.
pub fn response_by_rate(
    model: &Model,
    geometry: &ContactGeometry,
    law: &ContactLaw,
    s: &State,
    p: (Gap, f64, f64),
) -> Option<Response> {
    let branch = if p.2 > 0.0 {
        Branch::Loading
    } else {
        Branch::Unloading
    };
    response_at(model, geometry, law, s, branch, p)
}

/// The contact force at a state on a branch (`None` when not touching).
pub fn response(
    model: &Model,
    geometry: &ContactGeometry,
    law: &ContactLaw,
    s: &State,
    branch: Branch,
) -> Option<Response> {
    response_at(
        model,
        geometry,
        law,
        s,
        branch,
        penetration(model, geometry, s),
    )
}

/// [`response`] from an already computed [`penetration`] (one parry query
/// fewer).
pub fn response_at(
    model: &Model,
    geometry: &ContactGeometry,
    law: &ContactLaw,
    s: &State,
    branch: Branch,
    (gap, delta, rate): (Gap, f64, f64),
) -> Option<Response> {
    if delta <= 0.0 {
        return None;
    }
    Some(response_touching(
        model,
        geometry,
        law,
        s,
        branch,
        (gap, delta, rate),
    ))
}

/// The contact force at a state while the law's mode is touching on
/// `branch`, whatever the sign of the penetration (see
/// [`ContactLaw::touching_force_n`]).
pub fn response_touching(
    model: &Model,
    geometry: &ContactGeometry,
    law: &ContactLaw,
    s: &State,
    branch: Branch,
    p: (Gap, f64, f64),
) -> Response {
    let k = model.head_kinematics(s, &Trig::of(s));
    response_touching_with(model, geometry, law, s, branch, p, &k)
}

/// [`response_touching`] from the head's kinematics at the state.
pub(crate) fn response_touching_with(
    model: &Model,
    geometry: &ContactGeometry,
    law: &ContactLaw,
    s: &State,
    branch: Branch,
    (gap, delta, rate): (Gap, f64, f64),
    k: &HeadKinematics,
) -> Response {
    let fn_ = law.touching_force_n(delta, rate, branch);
    let n = gap.normal;
    let t = [-n[1], n[0]];
    let center = k.center;
    let r = geometry.head.radius_m;
    let point = [center[0] - r * n[0], center[1] - r * n[1]];
    // velocity of body 3's material point there: the centre's plus ω3 × offset
    // (θ clockwise positive: ∂p/∂θ3 = (r_y, −r_x) for r = p − neck)
    let neck = k.neck;
    let arm = [point[0] - neck[0], point[1] - neck[1]];
    let vc = k.velocity;
    let offset = [point[0] - center[0], point[1] - center[1]];
    let w3 = s.omega3_rad_per_s;
    let v_point = [vc[0] + w3 * offset[1], vc[1] - w3 * offset[0]];
    let slip = v_point[0] * t[0] + v_point[1] * t[1];
    let ft = -law.friction * fn_ * (slip / FRICTION_SLIP_M_PER_S).tanh();
    let force = [fn_ * n[0] + ft * t[0], fn_ * n[1] + ft * t[1]];
    // Jacobian of the contact point relative to body 1: columns for θ2, θ3
    let (s2, c2) = (k.sin2, k.cos2);
    let l2 = model.torso.length_m;
    let j2 = [l2 * c2, -l2 * s2];
    let j3 = [arm[1], -arm[0]];
    Response {
        gap,
        delta_m: delta,
        delta_rate_m_per_s: rate,
        force_n: force,
        point_m: point,
        generalized: [
            0.0,
            j2[0] * force[0] + j2[1] * force[1],
            j3[0] * force[0] + j3[1] * force[1],
        ],
    }
}
