//! `occupant`: the planar three-body model of an unbelted car occupant in a
//! frontal impact (the paper in `shared/seeds`), solved two independent ways
//! (RK4 on its Lagrange equations, and the Rapier physics engine) and
//! compared.
//!
//! The flow: [`scenario`] (validated input) → [`model`] (the one model
//! description both solvers are built from) → [`solver`] (analytic and
//! engine, with [`model::contact`] detected and resolved the same way in both) →
//! [`history`] (typed channels, samples, streaming sinks) → [`compare`]
//! (differences, ISO/TS 18571, verdicts) and [`injury`] (CFC, HIC) →
//! [`report`] (CSV, JSON, figures, CI reports). [`run`] ties one scenario
//! together; [`check`] runs many and judges them; [`compare_csv`] judges
//! two history files; [`sweep`] runs a design of experiments over one
//! scenario, on one machine or in shards; [`results`] holds what they
//! produce and the reports read; [`io`] holds the file formats (CSV,
//! ISO-MME) and writes everything whole (files, sets of files, folders
//! swapped into place, locks, the ownership marker).

pub mod check;
pub mod compare;
pub mod compare_csv;
pub mod history;
pub mod injury;
pub mod io;
pub mod model;
pub mod report;
pub mod results;
pub mod run;
pub mod scenario;
pub mod solver;
pub mod sweep;

pub use model::Model;
pub use scenario::Scenario;
