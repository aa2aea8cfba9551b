//! The generalized state of the model and its accelerations: the data a
//! [`super::Sample`] holds (the model computes them, in `crate::model`).

/// Generalized coordinates q = (x1, θ2, θ3) and velocities q̇.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    /// x1, body 1's (the car's) displacement \[m\].
    pub x1_m: f64,
    /// θ2, the torso's angle from the vertical, forward positive \[rad\].
    pub theta2_rad: f64,
    /// θ3, the neck/head's angle from the vertical, forward positive \[rad\].
    pub theta3_rad: f64,
    /// ẋ1 \[m/s\].
    pub v1_m_per_s: f64,
    /// θ̇2 \[rad/s\].
    pub omega2_rad_per_s: f64,
    /// θ̇3 \[rad/s\].
    pub omega3_rad_per_s: f64,
}

/// Generalized accelerations q̈ = (a1, ε2, ε3).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Accelerations {
    /// ẍ1 \[m/s²\].
    pub a1_m_per_s2: f64,
    /// θ̈2 \[rad/s²\].
    pub eps2_rad_per_s2: f64,
    /// θ̈3 \[rad/s²\].
    pub eps3_rad_per_s2: f64,
}

impl State {
    /// As the ODE state vector y = (x1, θ2, θ3, ẋ1, θ̇2, θ̇3).
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.x1_m,
            self.theta2_rad,
            self.theta3_rad,
            self.v1_m_per_s,
            self.omega2_rad_per_s,
            self.omega3_rad_per_s,
        ]
    }

    /// From the ODE state vector y = (x1, θ2, θ3, ẋ1, θ̇2, θ̇3).
    pub fn from_array(y: &[f64; 6]) -> State {
        State {
            x1_m: y[0],
            theta2_rad: y[1],
            theta3_rad: y[2],
            v1_m_per_s: y[3],
            omega2_rad_per_s: y[4],
            omega3_rad_per_s: y[5],
        }
    }

    /// Every coordinate and velocity is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|x| x.is_finite())
    }
}
