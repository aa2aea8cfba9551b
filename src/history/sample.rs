//! One row of a time history (built from the model's state by
//! `Sample::new`, in `crate::model`).

use super::{Accelerations, Channel, State};

/// The model's state and the channels derived from it at one output time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// The output time \[s\].
    pub t_s: f64,
    /// The model's state (x1, θ2, θ3 and their rates).
    pub state: State,
    /// The accelerations, from the equations of motion at the state (not by
    /// differencing).
    pub accelerations: Accelerations,
    /// The speed of CG3 relative to body 1's frame \[m/s\] (paper eq. 25).
    pub v_cg3_rel_m_per_s: f64,
    /// The total energy T + V \[J\], the contact law's elastic energy included.
    pub energy_j: f64,
    /// Absolute acceleration of the head centre.
    pub head_accel_m_per_s2: [f64; 2],
    /// The head's largest penetration into a panel \[m\] (0 without a
    /// `[contact]` law).
    pub penetration_m: f64,
    /// The magnitude of the total contact force on the head \[N\], every panel's
    /// added (0 without a `[contact]` law).
    pub contact_force_n: f64,
    /// The torso CG's (the chest's) absolute acceleration (x, y) \[m/s²\].
    pub chest_accel_m_per_s2: [f64; 2],
    /// The force of the torso on the head at the neck hinge (x, y), ground
    /// frame \[N\]: m3·a_G3 − m3·g − F_contact.
    pub neck_force_n: [f64; 2],
    /// The neck force along body 3, tension positive, and across it
    /// \[N\]: [`neck_axial_shear_n`] of `neck_force_n` at θ3, computed
    /// once with the sample from the sine and cosine of θ3 the solver
    /// already has.
    pub neck_axial_shear_n: [f64; 2],
    /// The neck's spring and damper moment, k23·(θ3 − θ2) + c23·(ω3 − ω2)
    /// \[N·m\], flexion positive.
    pub neck_moment_n_m: f64,
    /// The head CG's forward displacement relative to the car since t = 0
    /// \[m\].
    pub head_excursion_x_m: f64,
    /// Under a pulse: the work the prescribed motion has done on the
    /// occupant since t = 0 \[J\], what its energy balance is judged by (0
    /// otherwise). Not a channel of the histories.
    pub pulse_work_j: f64,
    /// The energy the dampers (c01, c12, c23) have dissipated since t = 0
    /// \[J\], D ≥ 0, integrated by each solver along its own trajectory: the
    /// energy balance is E + D − W. 0 undamped. Not a channel.
    pub damped_j: f64,
}

impl Sample {
    /// The sample with the prescribed motion's work so far.
    pub fn with_pulse_work(mut self, work_j: f64) -> Sample {
        self.pulse_work_j = work_j;
        self
    }

    /// The sample with the dampers' dissipation so far.
    pub fn with_damped(mut self, damped_j: f64) -> Sample {
        self.damped_j = damped_j;
        self
    }

    /// The energy balance a run is judged by, E + D − W: constant for the
    /// model without contact, whatever its dampers and pulse.
    pub fn energy_balance_j(&self) -> f64 {
        self.energy_j + self.damped_j - self.pulse_work_j
    }

    /// The sample's value of a channel, in the channel's SI unit.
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
                self.head_accel_m_per_s2[0].hypot(self.head_accel_m_per_s2[1]) / super::G
            }
            Channel::Penetration => self.penetration_m,
            Channel::ContactForce => self.contact_force_n,
            Channel::ChestAx => self.chest_accel_m_per_s2[0],
            Channel::ChestAy => self.chest_accel_m_per_s2[1],
            Channel::ChestAG => {
                self.chest_accel_m_per_s2[0].hypot(self.chest_accel_m_per_s2[1]) / super::G
            }
            Channel::NeckMoment => self.neck_moment_n_m,
            Channel::NeckFx => self.neck_force_n[0],
            Channel::NeckFy => self.neck_force_n[1],
            Channel::NeckAxial => self.neck_axial_shear_n[0],
            Channel::NeckShear => self.neck_axial_shear_n[1],
            Channel::HeadExcursionX => self.head_excursion_x_m,
        }
    }

    /// The first channel in [`Channel::ALL`] order whose value is not
    /// finite, if any. Checked on the stored numbers first: when every one
    /// is finite and no resultant or projection can overflow (each axis
    /// below 1e300), every channel is finite and no channel is computed.
    pub fn first_non_finite(&self) -> Option<Channel> {
        let (s, a) = (&self.state, &self.accelerations);
        let [ax, ay] = self.head_accel_m_per_s2;
        let [cx, cy] = self.chest_accel_m_per_s2;
        let [fx, fy] = self.neck_force_n;
        let [axial, shear] = self.neck_axial_shear_n;
        let stored = [
            s.x1_m,
            s.v1_m_per_s,
            s.theta2_rad,
            s.theta3_rad,
            s.omega2_rad_per_s,
            s.omega3_rad_per_s,
            a.a1_m_per_s2,
            a.eps2_rad_per_s2,
            a.eps3_rad_per_s2,
            self.v_cg3_rel_m_per_s,
            self.energy_j,
            self.penetration_m,
            self.contact_force_n,
            self.neck_moment_n_m,
            self.head_excursion_x_m,
            fx,
            fy,
            axial,
            shear,
        ];
        // each axis below 1e300: the resultants, the only channels computed
        // here, cannot overflow. Both by `&`, not `&&`: every value is
        // judged without a branch (a NaN is neither finite nor below 1e300).
        let small = [ax, ay, cx, cy]
            .iter()
            .fold(true, |ok, v| ok & (v.abs() < 1e300));
        let finite = stored.iter().fold(true, |ok, v| ok & v.is_finite());
        if finite & small {
            return None;
        }
        Channel::ALL
            .iter()
            .copied()
            .find(|c| !self.value(*c).is_finite())
    }

    /// The channel values in [`Channel::ALL`] order.
    pub fn values(&self) -> [f64; Channel::ALL.len()] {
        Channel::ALL.map(|c| self.value(c))
    }
}

/// The neck force `[fx, fy]` along body 3 (tension positive) and across it
/// (positive along (cos θ3, −sin θ3)) \[N\]: −F·e3 and F·n3, with e3 =
/// (sin θ3, cos θ3) the hinge-to-head direction; `sin3`, `cos3` are θ3's
/// (from one `sin_cos`).
pub fn neck_axial_shear_n([fx, fy]: [f64; 2], sin3: f64, cos3: f64) -> [f64; 2] {
    [-(fx * sin3 + fy * cos3), fx * cos3 - fy * sin3]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_non_finite_channel_is_the_one_the_channel_list_finds() {
        // every channel made non-finite in turn, through the field it reads
        let clean = Sample {
            t_s: 0.0,
            state: State::default(),
            accelerations: Accelerations::default(),
            v_cg3_rel_m_per_s: 0.0,
            energy_j: 0.0,
            head_accel_m_per_s2: [0.0; 2],
            penetration_m: 0.0,
            contact_force_n: 0.0,
            chest_accel_m_per_s2: [0.0; 2],
            neck_force_n: [0.0; 2],
            neck_axial_shear_n: [0.0; 2],
            neck_moment_n_m: 0.0,
            head_excursion_x_m: 0.0,
            pulse_work_j: 0.0,
            damped_j: 0.0,
        };
        assert_eq!(clean.first_non_finite(), None);
        let mut overflowing = clean;
        overflowing.head_accel_m_per_s2 = [1.5e308, 1.5e308];
        let find = |s: &Sample| Channel::ALL.into_iter().find(|c| !s.value(*c).is_finite());
        assert_eq!(find(&overflowing), Some(Channel::HeadAG));
        assert_eq!(overflowing.first_non_finite(), Some(Channel::HeadAG));
        let mut overflowing = clean;
        overflowing.chest_accel_m_per_s2 = [1.5e308, 1.5e308];
        assert_eq!(overflowing.first_non_finite(), Some(Channel::ChestAG));
        // a neck force whose projection along body 3 overflows
        let mut overflowing = clean;
        overflowing.state.theta3_rad = std::f64::consts::FRAC_PI_4;
        overflowing.neck_force_n = [-1.5e308, -1.5e308];
        let (sin3, cos3) = overflowing.state.theta3_rad.sin_cos();
        overflowing.neck_axial_shear_n = neck_axial_shear_n(overflowing.neck_force_n, sin3, cos3);
        assert_eq!(find(&overflowing), Some(Channel::NeckAxial));
        assert_eq!(overflowing.first_non_finite(), Some(Channel::NeckAxial));
        for field in 0..24 {
            let mut s = clean;
            let nan = f64::NAN;
            match field {
                0 => s.state.x1_m = nan,
                1 => s.state.v1_m_per_s = nan,
                2 => s.state.theta2_rad = nan,
                3 => s.state.theta3_rad = nan,
                4 => s.state.omega2_rad_per_s = nan,
                5 => s.state.omega3_rad_per_s = nan,
                6 => s.accelerations.a1_m_per_s2 = nan,
                7 => s.accelerations.eps2_rad_per_s2 = nan,
                8 => s.accelerations.eps3_rad_per_s2 = f64::INFINITY,
                9 => s.v_cg3_rel_m_per_s = nan,
                10 => s.energy_j = nan,
                11 => s.head_accel_m_per_s2[0] = nan,
                12 => s.head_accel_m_per_s2[1] = f64::NEG_INFINITY,
                13 => s.penetration_m = nan,
                14 => s.contact_force_n = nan,
                15 => s.chest_accel_m_per_s2[0] = nan,
                16 => s.chest_accel_m_per_s2[1] = f64::INFINITY,
                17 => s.neck_force_n[0] = nan,
                18 => s.neck_force_n[1] = nan,
                19 => s.neck_moment_n_m = nan,
                20 => s.head_excursion_x_m = nan,
                21 => s.neck_axial_shear_n[0] = nan,
                22 => s.neck_axial_shear_n[1] = f64::INFINITY,
                _ => s.pulse_work_j = nan, // not a channel
            }
            assert_eq!(s.first_non_finite(), find(&s), "field {field}");
            assert_eq!(s.first_non_finite().is_none(), field == 23, "field {field}");
        }
    }
}
