//! One row of a time history.

use super::Channel;
use crate::model::{Accelerations, Model, State};

/// The model's state and the channels derived from it at one output time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t_s: f64,
    pub state: State,
    pub accelerations: Accelerations,
    pub v_cg3_rel_m_per_s: f64,
    pub energy_j: f64,
    /// Absolute acceleration of the head centre.
    pub head_accel_m_per_s2: [f64; 2],
    pub penetration_m: f64,
    pub contact_force_n: f64,
    /// Under a pulse: the work the prescribed motion has done on the
    /// occupant since t = 0 \[J\], what its energy balance is judged by (0
    /// otherwise). Not a channel of the histories.
    pub pulse_work_j: f64,
}

impl Sample {
    /// A sample from a state and its accelerations (which each solver obtains
    /// its own way); the derived channels use the one model's formulas.
    pub fn new(model: &Model, t_s: f64, state: State, accelerations: Accelerations) -> Sample {
        let (derived, head_accel) = model.derived_and_head_acceleration(&state, &accelerations);
        Sample {
            t_s,
            state,
            accelerations,
            v_cg3_rel_m_per_s: derived.v_cg3_rel_m_per_s,
            energy_j: derived.energy_j,
            head_accel_m_per_s2: head_accel,
            penetration_m: derived.penetration_m,
            contact_force_n: derived.contact_force_n,
            pulse_work_j: 0.0,
        }
    }

    /// The sample with the prescribed motion's work so far.
    pub fn with_pulse_work(mut self, work_j: f64) -> Sample {
        self.pulse_work_j = work_j;
        self
    }

    pub fn value(&self, channel: Channel) -> f64 {
        let (s, a) = (&self.state, &self.accelerations);
        match channel {
            Channel::X1 => s.x1_m,
            Channel::V1 => s.v1_m_per_s,
            Channel::A1 => a.a1_m_per_s2,
            Channel::Theta2 => s.theta2_rad,
            Channel::Theta3 => s.theta3_rad,
            Channel::Omega2 => s.omega2_rad_per_s,
            Channel::Omega3 => s.omega3_rad_per_s,
            Channel::Eps2 => a.eps2_rad_per_s2,
            Channel::Eps3 => a.eps3_rad_per_s2,
            Channel::VCg3Rel => self.v_cg3_rel_m_per_s,
            Channel::Energy => self.energy_j,
            Channel::HeadAx => self.head_accel_m_per_s2[0],
            Channel::HeadAy => self.head_accel_m_per_s2[1],
            Channel::HeadAG => {
                self.head_accel_m_per_s2[0].hypot(self.head_accel_m_per_s2[1])
                    / crate::injury::hic::G
            }
            Channel::Penetration => self.penetration_m,
            Channel::ContactForce => self.contact_force_n,
        }
    }

    /// The channel values in [`Channel::ALL`] order.
    pub fn values(&self) -> [f64; Channel::ALL.len()] {
        Channel::ALL.map(|c| self.value(c))
    }
}
