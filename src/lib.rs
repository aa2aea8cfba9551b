//! `occupant`: the planar three-body model of an unbelted car occupant in a
//! frontal impact (the paper in `shared/seeds`), solved by RK4 on its
//! Lagrange equations.
//!
//! The flow reads in module order: [`scenario`] (validated input) →
//! [`model`] (the one model description) → [`solver`] → [`history`]
//! (channels, samples, sinks) → [`report`]; [`run`] ties them together.

pub mod check;
pub mod compare;
pub mod contact;
pub mod history;
pub mod injury;
pub mod model;
pub mod output;
pub mod report;
pub mod run;
pub mod scenario;
pub mod solver;

pub use model::Model;
pub use scenario::Scenario;
