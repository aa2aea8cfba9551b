//! Reports: they only read results. `summary` is the machine-readable record
//! of a run, `table` the text the CLI prints. The reports of `check`,
//! `compare` and `sweep` are one [`model`] (a document of sections, tables
//! of typed cells, figures and notes; JUnit's test suites; a serde record),
//! filled once by `check` and `sweep::report`, and rendered by one file
//! per format: [`markdown`], [`html`], [`junit`], [`json`].

pub mod animation;
pub mod check;
pub mod comparison;
pub mod escape;
pub mod html;
pub mod iso_mme;
pub mod json;
pub mod junit;
pub mod markdown;
pub mod model;
pub mod plots;
pub mod poses;
pub mod summary;
pub mod sweep;
pub mod table;
