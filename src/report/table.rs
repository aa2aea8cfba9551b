//! The short table of key figures `occupant run` prints.

use super::summary::RunSummary;
use std::fmt::Write;

fn opt(x: Option<f64>, scale: f64, digits: usize) -> String {
    x.map_or_else(
        || "never".to_owned(),
        |v| format!("{:.*}", digits, v * scale),
    )
}

/// Key figures, one line each, solvers side by side.
pub fn key_figures(summary: &RunSummary) -> String {
    let a = &summary.analytic.figures;
    let rows: Vec<(&str, String)> = vec![
        ("max x1 [m]", format!("{:.6}", a.max_x1_m)),
        ("  at t [ms]", format!("{:.4}", a.t_max_x1_s * 1e3)),
        ("v1 = 0 at t [ms]", opt(a.t_v1_zero_s, 1e3, 4)),
        ("theta2 at t_end [rad]", format!("{:.6}", a.theta2_end_rad)),
        ("theta3 at t_end [rad]", format!("{:.6}", a.theta3_end_rad)),
        (
            "max v_cg3_rel [m/s]",
            format!("{:.5}", a.max_v_cg3_rel_m_per_s),
        ),
        ("  at t [ms]", format!("{:.3}", a.t_max_v_cg3_rel_s * 1e3)),
        ("energy drift (rel.)", format!("{:.2e}", a.energy_drift_rel)),
    ];
    let mut out = String::new();
    let _ = writeln!(
        out,
        "scenario {} (t_end {} s, {} rows)",
        summary.scenario, a.t_end_s, a.rows
    );
    let _ = writeln!(out, "{:<24} {:>14}", "", "analytic");
    for (label, value) in rows {
        let _ = writeln!(out, "{label:<24} {value:>14}");
    }
    out
}
