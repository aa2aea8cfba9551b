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
}

impl Sample {
    /// A sample from a state and its accelerations (which each solver obtains
    /// its own way); the derived channels use the one model's formulas.
    pub fn new(model: &Model, t_s: f64, state: State, accelerations: Accelerations) -> Sample {
        let derived = model.derived(&state);
        Sample {
            t_s,
            state,
            accelerations,
            v_cg3_rel_m_per_s: derived.v_cg3_rel_m_per_s,
            energy_j: derived.energy_j,
        }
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
        }
    }

    /// The channel values in [`Channel::ALL`] order.
    pub fn values(&self) -> [f64; Channel::ALL.len()] {
        Channel::ALL.map(|c| self.value(c))
    }
}
