//! The integration tests, in one test binary (as ripgrep does): each file
//! beside this one is a module, so the crate and its dependencies (Rapier
//! among them) are linked once, not once per file. Run one file's tests
//! with a filter on its module path, e.g.
//! `cargo test --release --locked --test main cli_run::`.

mod common;
mod lab_fixtures;

mod analytic_validation;
mod check_cli;
mod cli_run;
mod compare_cli;
mod contact_validation;
mod csv_fuzz;
mod damping_validation;
mod dop853_validation;
mod engine_validation;
mod first_hour;
mod hostile_inputs;
mod hostile_sweeps;
mod impact_validation;
mod injury_channels;
mod injury_tools;
mod iso_mme;
mod pulse_validation;
mod readme_commands;
mod report_browser;
mod report_snapshots;
mod run_limits;
mod run_plan;
mod run_processes;
mod scenario_fuzz;
mod sweep_cli;
