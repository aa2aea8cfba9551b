//! Injury criteria and the channel filters they are computed on.

pub mod cfc;
pub mod hic;
pub mod tools;
