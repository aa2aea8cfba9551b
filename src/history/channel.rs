//! The typed list of channels every time history carries. CSV headers,
//! summaries and comparisons are all derived from [`Channel::ALL`].

/// One channel of a time history (paper figs. 4–6, plus energy).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Channel {
    /// `x1_m`: body 1's (the car's) displacement along x \[m\], 0 at impact,
    /// positive forward.
    X1,
    /// `v1_m_per_s`: body 1's velocity ẋ1 \[m/s\], positive forward.
    V1,
    /// `a1_m_per_s2`: body 1's acceleration ẍ1 \[m/s²\] (negative while the car
    /// decelerates).
    A1,
    /// `theta2_rad`: the torso's (body 2's) angle θ2 from the vertical \[rad\],
    /// positive when its top moves forward.
    Theta2,
    /// `theta3_rad`: the neck and head's (body 3's) angle θ3 from the vertical
    /// \[rad\], positive forward.
    Theta3,
    /// `omega2_rad_per_s`: the torso's angular velocity θ̇2 \[rad/s\].
    Omega2,
    /// `omega3_rad_per_s`: the neck and head's angular velocity θ̇3 \[rad/s\].
    Omega3,
    /// `eps2_rad_per_s2`: the torso's angular acceleration θ̈2 \[rad/s²\].
    Eps2,
    /// `eps3_rad_per_s2`: the neck and head's angular acceleration θ̈3 \[rad/s²\].
    Eps3,
    /// `v_cg3_rel_m_per_s`: the speed of CG3 relative to body 1's frame \[m/s\]
    /// (paper eq. 25).
    VCg3Rel,
    /// `energy_j`: the total energy T + V \[J\], the contact law's elastic energy
    /// included.
    Energy,
    /// `head_ax_m_per_s2`: the head centre's absolute acceleration along x \[m/s²\].
    HeadAx,
    /// `head_ay_m_per_s2`: the head centre's absolute acceleration along y \[m/s²\].
    HeadAy,
    /// `head_a_g`: the head centre's resultant absolute acceleration \[g\],
    /// unfiltered.
    HeadAG,
    /// `penetration_m`: the head's largest penetration into a panel \[m\] (0
    /// without a `[contact]` law).
    Penetration,
    /// `contact_force_n`: the magnitude of the total contact force on the head
    /// \[N\] (0 without a `[contact]` law).
    ContactForce,
    /// `chest_ax_m_per_s2`: the torso's CG (the chest's, in this model)
    /// absolute acceleration along x \[m/s²\], x forward.
    ChestAx,
    /// `chest_ay_m_per_s2`: the torso's CG absolute acceleration along y
    /// \[m/s²\], y up.
    ChestAy,
    /// `chest_a_g`: the resultant of the chest's two axes \[g\], unfiltered.
    ChestAG,
    /// `neck_moment_n_m`: the moment of the neck's spring and damper,
    /// k23·(θ3 − θ2) + c23·(ω3 − ω2) \[N·m\], flexion (head forward of the
    /// torso) positive.
    NeckMoment,
    /// `neck_fx_n`: the force of the torso on the head at the neck hinge
    /// along x \[N\] (ground frame): m3·a_G3 − m3·g − F_contact.
    NeckFx,
    /// `neck_fy_n`: the same force along y \[N\].
    NeckFy,
    /// `neck_axial_n`: that force along body 3 \[N\], tension (the torso
    /// pulling the head towards the hinge) positive.
    NeckAxial,
    /// `neck_shear_n`: that force across body 3 \[N\], positive along
    /// (cos θ3, −sin θ3): forward for an upright head.
    NeckShear,
    /// `head_excursion_x_m`: the head CG's forward displacement relative to
    /// the car since t = 0 \[m\].
    HeadExcursionX,
}

impl Channel {
    /// Every channel, in CSV column order (after `t_s`).
    pub const ALL: [Channel; 25] = [
        Channel::X1,
        Channel::V1,
        Channel::A1,
        Channel::Theta2,
        Channel::Theta3,
        Channel::Omega2,
        Channel::Omega3,
        Channel::Eps2,
        Channel::Eps3,
        Channel::VCg3Rel,
        Channel::Energy,
        Channel::HeadAx,
        Channel::HeadAy,
        Channel::HeadAG,
        Channel::Penetration,
        Channel::ContactForce,
        Channel::ChestAx,
        Channel::ChestAy,
        Channel::ChestAG,
        Channel::NeckMoment,
        Channel::NeckFx,
        Channel::NeckFy,
        Channel::NeckAxial,
        Channel::NeckShear,
        Channel::HeadExcursionX,
    ];

    /// Column name, with its unit as a suffix.
    pub const fn name(self) -> &'static str {
        match self {
            Channel::X1 => "x1_m",
            Channel::V1 => "v1_m_per_s",
            Channel::A1 => "a1_m_per_s2",
            Channel::Theta2 => "theta2_rad",
            Channel::Theta3 => "theta3_rad",
            Channel::Omega2 => "omega2_rad_per_s",
            Channel::Omega3 => "omega3_rad_per_s",
            Channel::Eps2 => "eps2_rad_per_s2",
            Channel::Eps3 => "eps3_rad_per_s2",
            Channel::VCg3Rel => "v_cg3_rel_m_per_s",
            Channel::Energy => "energy_j",
            Channel::HeadAx => "head_ax_m_per_s2",
            Channel::HeadAy => "head_ay_m_per_s2",
            Channel::HeadAG => "head_a_g",
            Channel::Penetration => "penetration_m",
            Channel::ContactForce => "contact_force_n",
            Channel::ChestAx => "chest_ax_m_per_s2",
            Channel::ChestAy => "chest_ay_m_per_s2",
            Channel::ChestAG => "chest_a_g",
            Channel::NeckMoment => "neck_moment_n_m",
            Channel::NeckFx => "neck_fx_n",
            Channel::NeckFy => "neck_fy_n",
            Channel::NeckAxial => "neck_axial_n",
            Channel::NeckShear => "neck_shear_n",
            Channel::HeadExcursionX => "head_excursion_x_m",
        }
    }

    /// Unit, as printed in tables.
    pub const fn unit(self) -> &'static str {
        match self {
            Channel::X1 | Channel::Penetration | Channel::HeadExcursionX => "m",
            Channel::V1 | Channel::VCg3Rel => "m/s",
            Channel::A1
            | Channel::HeadAx
            | Channel::HeadAy
            | Channel::ChestAx
            | Channel::ChestAy => "m/s²",
            Channel::HeadAG | Channel::ChestAG => "g",
            Channel::ContactForce
            | Channel::NeckFx
            | Channel::NeckFy
            | Channel::NeckAxial
            | Channel::NeckShear => "N",
            Channel::NeckMoment => "N·m",
            Channel::Theta2 | Channel::Theta3 => "rad",
            Channel::Omega2 | Channel::Omega3 => "rad/s",
            Channel::Eps2 | Channel::Eps3 => "rad/s²",
            Channel::Energy => "J",
        }
    }

    /// What the channel is, for documentation and reports.
    pub const fn description(self) -> &'static str {
        match self {
            Channel::X1 => "displacement of body 1 (car) along x",
            Channel::V1 => "velocity of body 1",
            Channel::A1 => "acceleration of body 1",
            Channel::Theta2 => "torso angle from the vertical, forward positive",
            Channel::Theta3 => "neck/head angle from the vertical, forward positive",
            Channel::Omega2 => "torso angular velocity",
            Channel::Omega3 => "neck/head angular velocity",
            Channel::Eps2 => "torso angular acceleration",
            Channel::Eps3 => "neck/head angular acceleration",
            Channel::VCg3Rel => "speed of CG3 relative to body 1 (eq. 25)",
            Channel::Energy => "total energy T + V (with the contact law's elastic energy)",
            Channel::HeadAx => "absolute acceleration of the head centre along x",
            Channel::HeadAy => "absolute acceleration of the head centre along y",
            Channel::HeadAG => "resultant head-centre acceleration in g (9.80665 m/s²), unfiltered",
            Channel::Penetration => {
                "head's largest penetration into a panel under the [contact] law (0 without one; each panel's in <solver>_panels.csv)"
            }
            Channel::ContactForce => {
                "magnitude of the total contact force on the head, every panel's added (0 without a [contact] law)"
            }
            Channel::ChestAx => "absolute acceleration of the torso's CG (the chest) along x",
            Channel::ChestAy => "absolute acceleration of the torso's CG (the chest) along y",
            Channel::ChestAG => {
                "resultant chest (torso CG) acceleration in g (9.80665 m/s²), unfiltered"
            }
            Channel::NeckMoment => {
                "moment of the neck's spring and damper, k23·(θ3 − θ2) + c23·(ω3 − ω2), flexion positive"
            }
            Channel::NeckFx => {
                "force of the torso on the head at the neck hinge along x: m3·a_G3 − m3·g − F_contact"
            }
            Channel::NeckFy => "force of the torso on the head at the neck hinge along y",
            Channel::NeckAxial => "that neck force along body 3, tension positive",
            Channel::NeckShear => {
                "that neck force across body 3, positive along (cos θ3, −sin θ3): forward for an upright head"
            }
            Channel::HeadExcursionX => {
                "head CG's forward displacement relative to the car since t = 0"
            }
        }
    }

    /// Whether the ISO/TS 18571 rating applies: not to the energy, a
    /// conserved quantity whose reference slope is zero (E_S would only
    /// measure the candidate's drift, which the tolerance judges already).
    pub const fn iso18571_rated(self) -> bool {
        !matches!(self, Channel::Energy)
    }

    /// Whether the channel is computed from the accelerations (ẍ1, θ̈2,
    /// θ̈3), not from the state alone: the engine's accelerations are
    /// differences over its own steps, so these agree with the analytic
    /// solver's to the engine's first-order accuracy, not to round-off.
    pub const fn from_accelerations(self) -> bool {
        matches!(
            self,
            Channel::A1
                | Channel::Eps2
                | Channel::Eps3
                | Channel::HeadAx
                | Channel::HeadAy
                | Channel::HeadAG
                | Channel::ChestAx
                | Channel::ChestAy
                | Channel::ChestAG
                | Channel::NeckFx
                | Channel::NeckFy
                | Channel::NeckAxial
                | Channel::NeckShear
        )
    }

    /// The channel of that column name (as in the CSV header, e.g. `x1_m`), if any.
    pub fn from_name(name: &str) -> Option<Channel> {
        Channel::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// The time column's name.
pub const TIME_COLUMN: &str = "t_s";
