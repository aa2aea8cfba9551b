//! Reports: they only read results. `summary` is the machine-readable record
//! of a run, `table` the text the CLI prints.

pub mod animation;
pub mod check;
pub mod comparison;
pub mod escape;
pub mod iso_mme;
pub mod plots;
pub mod poses;
pub mod summary;
pub mod sweep;
pub mod table;
