//! The validated scenario as the solvers see it, every default filled in,
//! SI units in the names: what `summary.json` records under `resolved`.

use super::{AnalyticMethod, PulseShape, Scenario, VehicleMotion};
use serde::Serialize;
use std::collections::BTreeMap;

/// The resolved scenario, serialized into `summary.json` (`resolved`).
#[derive(Debug, Serialize)]
pub struct Resolved<'a> {
    name: &'a str,
    description: Option<&'a str>,
    vehicle: Vehicle,
    /// `null` when body 1 is free on its front structure.
    pulse: Option<Pulse<'a>>,
    occupant: Occupant,
    initial: Initial,
    environment: Environment,
    simulation: Simulation,
    /// The method that ran, resolved once for every command.
    analytic: Analytic,
    engine: Engine,
    head: Option<Head>,
    panel: Vec<Panel<'a>>,
    contact: Option<Contact>,
    tolerance: Tolerance<'a>,
}

#[derive(Debug, Serialize)]
struct Vehicle {
    speed_m_per_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    mass_kg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    front_stiffness_n_per_m: Option<f64>,
    /// Written only when set, so that an undamped summary is the paper's.
    #[serde(skip_serializing_if = "is_zero")]
    front_damping_n_s_per_m: f64,
}

/// A damper left at its default (0) is not written.
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

#[derive(Debug, Serialize)]
struct Pulse<'a> {
    shape: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    peak_deceleration_m_per_s2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    duration_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rise_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    plateau_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fall_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    samples_t_s_a1_m_per_s2: Option<&'a [(f64, f64)]>,
}

#[derive(Debug, Serialize)]
struct Occupant {
    torso_mass_kg: f64,
    torso_length_m: f64,
    head_mass_kg: f64,
    head_length_m: f64,
    hip_stiffness_n_m_per_rad: f64,
    neck_stiffness_n_m_per_rad: f64,
    #[serde(skip_serializing_if = "is_zero")]
    hip_damping_n_m_s_per_rad: f64,
    #[serde(skip_serializing_if = "is_zero")]
    neck_damping_n_m_s_per_rad: f64,
}

#[derive(Debug, Serialize)]
struct Initial {
    x1_m: f64,
    theta2_rad: f64,
    theta3_rad: f64,
    omega2_rad_per_s: f64,
    omega3_rad_per_s: f64,
}

#[derive(Debug, Serialize)]
struct Environment {
    gravity_m_per_s2: f64,
}

#[derive(Debug, Serialize)]
struct Simulation {
    t_end_s: f64,
    output_interval_s: f64,
    stop_at_contact: bool,
}

/// RK4's step, or DOP853's tolerances: the keys of the method that ran.
#[derive(Debug, Serialize)]
struct Analytic {
    method: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    dt_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rtol: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    atol: Option<f64>,
}

#[derive(Debug, Serialize)]
struct Engine {
    dt_s: f64,
    substeps: u32,
    richardson: bool,
}

#[derive(Debug, Serialize)]
struct Head {
    radius_m: f64,
    center_from_neck_m: f64,
}

#[derive(Debug, Serialize)]
struct Panel<'a> {
    name: &'a str,
    points_m: &'a [[f64; 2]],
}

#[derive(Debug, Serialize)]
struct Contact {
    stiffness_n_per_m: f64,
    exponent: f64,
    damping_n_s_per_m: f64,
    unloading: f64,
    friction: f64,
}

#[derive(Debug, Serialize)]
struct Tolerance<'a> {
    max_abs: BTreeMap<&'a str, f64>,
    max_rel_to_peak: f64,
    contact_time_s: f64,
    closing_speed_rel: f64,
    iso18571_min: f64,
    hic_rel: f64,
    peak_head_accel_rel: f64,
    contact_duration_s: f64,
    allow_partial: bool,
}

impl<'a> Resolved<'a> {
    /// The resolved view of `s`.
    pub fn of(s: &'a Scenario) -> Resolved<'a> {
        let (mass_kg, front_stiffness_n_per_m) = s.vehicle.front_structure().unzip();
        let pulse = match &s.vehicle.motion {
            VehicleMotion::FrontStructure { .. } => None,
            VehicleMotion::Pulse(shape) => {
                let mut p = Pulse {
                    shape: shape.name(),
                    peak_deceleration_m_per_s2: None,
                    duration_s: None,
                    rise_s: None,
                    plateau_s: None,
                    fall_s: None,
                    samples_t_s_a1_m_per_s2: None,
                };
                match shape {
                    PulseShape::HalfSine {
                        peak_m_per_s2,
                        duration_s,
                    }
                    | PulseShape::Haversine {
                        peak_m_per_s2,
                        duration_s,
                    } => {
                        p.peak_deceleration_m_per_s2 = Some(*peak_m_per_s2);
                        p.duration_s = Some(*duration_s);
                    }
                    PulseShape::Trapezoid {
                        peak_m_per_s2,
                        rise_s,
                        plateau_s,
                        fall_s,
                    } => {
                        p.peak_deceleration_m_per_s2 = Some(*peak_m_per_s2);
                        p.rise_s = Some(*rise_s);
                        p.plateau_s = Some(*plateau_s);
                        p.fall_s = Some(*fall_s);
                    }
                    PulseShape::Table { samples } => p.samples_t_s_a1_m_per_s2 = Some(samples),
                }
                Some(p)
            }
        };
        let (o, i, t) = (&s.occupant, &s.initial, &s.tolerance);
        let a = &s.analytic;
        Resolved {
            name: &s.name,
            description: s.description.as_deref(),
            vehicle: Vehicle {
                speed_m_per_s: s.vehicle.speed_m_per_s,
                mass_kg,
                front_stiffness_n_per_m,
                front_damping_n_s_per_m: s.vehicle.front_damping_n_s_per_m,
            },
            pulse,
            occupant: Occupant {
                torso_mass_kg: o.torso_mass_kg,
                torso_length_m: o.torso_length_m,
                head_mass_kg: o.head_mass_kg,
                head_length_m: o.head_length_m,
                hip_stiffness_n_m_per_rad: o.hip_stiffness_n_m_per_rad,
                neck_stiffness_n_m_per_rad: o.neck_stiffness_n_m_per_rad,
                hip_damping_n_m_s_per_rad: o.hip_damping_n_m_s_per_rad,
                neck_damping_n_m_s_per_rad: o.neck_damping_n_m_s_per_rad,
            },
            initial: Initial {
                x1_m: i.x1_m,
                theta2_rad: i.theta2_rad,
                theta3_rad: i.theta3_rad,
                omega2_rad_per_s: i.omega2_rad_per_s,
                omega3_rad_per_s: i.omega3_rad_per_s,
            },
            environment: Environment {
                gravity_m_per_s2: s.gravity_m_per_s2,
            },
            simulation: Simulation {
                t_end_s: s.simulation.t_end_s,
                output_interval_s: s.simulation.output_interval_s,
                stop_at_contact: s.simulation.stop_at_contact,
            },
            analytic: match a.method() {
                AnalyticMethod::Rk4 => Analytic {
                    method: AnalyticMethod::Rk4.name(),
                    dt_s: Some(a.dt_s),
                    rtol: None,
                    atol: None,
                },
                AnalyticMethod::Dop853 => Analytic {
                    method: AnalyticMethod::Dop853.name(),
                    dt_s: None,
                    rtol: Some(a.rtol),
                    atol: Some(a.atol),
                },
            },
            engine: Engine {
                dt_s: s.engine.dt_s,
                substeps: s.engine.substeps,
                richardson: s.engine.richardson,
            },
            head: s.head.as_ref().map(|h| Head {
                radius_m: h.radius_m,
                center_from_neck_m: h.center_from_neck_m,
            }),
            panel: s
                .panels
                .iter()
                .map(|p| Panel {
                    name: &p.name,
                    points_m: &p.points_m,
                })
                .collect(),
            contact: s.contact.as_ref().map(|c| Contact {
                stiffness_n_per_m: c.stiffness_n_per_m,
                exponent: c.exponent,
                damping_n_s_per_m: c.damping_n_s_per_m,
                unloading: c.unloading,
                friction: c.friction,
            }),
            tolerance: Tolerance {
                max_abs: t.max_abs.iter().map(|(c, v)| (c.as_str(), *v)).collect(),
                max_rel_to_peak: t.max_rel_to_peak,
                contact_time_s: t.contact_time_s,
                closing_speed_rel: t.closing_speed_rel,
                iso18571_min: t.iso18571_min,
                hic_rel: t.hic_rel,
                peak_head_accel_rel: t.peak_head_accel_rel,
                contact_duration_s: t.contact_duration_s,
                allow_partial: t.allow_partial,
            },
        }
    }
}
