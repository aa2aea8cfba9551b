//! The paper's scenario through the core alone (no command line, no
//! reports): builds with `--no-default-features`.
//!
//! ```text
//! cargo run --example paper --no-default-features            # analytic
//! cargo run --release --example paper --no-default-features -- --engine
//! ```
//!
//! Loads the built-in scenario (`scenarios/paper.toml`), runs the analytic
//! solver (and with `--engine` the Rapier cross-check, best in release),
//! and prints a few figures of each: the head's first contact, the final
//! angles, the energy balance.

use occupant::Scenario;
use occupant::simulate::solve;
use occupant::solver::{SolverKind, SolverResult};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let engine = std::env::args().skip(1).any(|a| a == "--engine");
    let scenario = Scenario::built_in();
    println!(
        "scenario {}: {} s, {} panel(s)",
        scenario.name,
        scenario.simulation.t_end_s,
        scenario.panels.len()
    );
    let mut kinds = vec![SolverKind::Analytic];
    if engine {
        kinds.push(SolverKind::Engine);
    }
    for kind in kinds {
        let result = solve(&scenario, kind)?;
        print_figures(kind, &result);
    }
    Ok(())
}

fn print_figures(kind: SolverKind, r: &SolverResult) {
    let f = &r.figures;
    println!("{} solver:", kind.name());
    match &r.contact {
        Some(c) => println!(
            "  head contact with {} at {:.2} ms, closing at {:.3} m/s",
            c.panel,
            c.t_s * 1e3,
            c.closing_speed_m_per_s
        ),
        None => println!("  no contact up to {:.1} ms", f.t_end_s * 1e3),
    }
    println!(
        "  at {:.2} ms: theta2 = {:.4} rad, theta3 = {:.4} rad",
        f.t_end_s * 1e3,
        f.theta2_end_rad,
        f.theta3_end_rad
    );
    println!(
        "  energy: {:.3} J at t = 0, {:.3} J at the end ({:+.3e} relative)",
        f.energy_initial_j, f.energy_end_j, f.energy_drift_rel
    );
    println!(
        "  hip travel {:.4} m (at {:.2} ms)",
        f.max_x1_m,
        f.t_max_x1_s * 1e3
    );
}
