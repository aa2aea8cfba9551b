//! The contact's input data: the law's parameters (`[contact]`) and the rule
//! a panel's points (`[[panel]].points_m`) must follow. The model builds the
//! law and the panels' shapes from them (`crate::model::contact`).

use rapier2d_f64::parry::math::Vector;
use rapier2d_f64::parry::shape::ConvexPolygon;

/// The contact law's parameters (`[contact]`), as the scenario gives
/// them; the law itself (forces, events) is `crate::model::contact::law`'s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// k \[N/m^e\].
    pub stiffness_n_per_m: f64,
    /// e, the exponent of the penetration.
    pub exponent: f64,
    /// c, while loading \[N·s/m\].
    pub damping_n_s_per_m: f64,
    /// Unloading force = `unloading` × loading force, in (0, 1].
    pub unloading: f64,
    /// μ, the Coulomb friction coefficient.
    pub friction: f64,
}

/// Coincident points closer than this are "repeated" \[m\].
const SAME_POINT_M: f64 = 1e-12;

/// The rule a panel's points follow: at least 3, finite, distinct, a convex
/// polygon listed in order around it (either winding). Returns the points
/// counter-clockwise; the error is the rule the points break.
pub fn convex_counter_clockwise(points: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, String> {
    let n = points.len();
    if n < 3 {
        return Err(format!("a panel needs at least 3 points, got {n}"));
    }
    if let Some(p) = points.iter().flatten().find(|v| !v.is_finite()) {
        return Err(format!("coordinate {p} is not finite"));
    }
    for i in 0..n {
        for j in i + 1..n {
            let d = (points[i][0] - points[j][0]).hypot(points[i][1] - points[j][1]);
            if d <= SAME_POINT_M {
                return Err(format!("points {i} and {j} are the same point"));
            }
        }
    }
    // Convex: every turn the same way, none straight, turning once round.
    let turn = |i: usize| {
        let (a, b, c) = (points[i], points[(i + 1) % n], points[(i + 2) % n]);
        let (e1, e2) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
        let cross = e1[0] * e2[1] - e1[1] * e2[0];
        let dot = e1[0] * e2[0] + e1[1] * e2[1];
        (cross, cross.atan2(dot))
    };
    let turns: Vec<(f64, f64)> = (0..n).map(turn).collect();
    let scale = points
        .iter()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1.0);
    if let Some(i) = turns
        .iter()
        .position(|t| t.0.abs() <= 1e-12 * scale * scale)
    {
        return Err(format!(
            "points {}, {} and {} are collinear: a convex polygon turns at every point",
            i,
            (i + 1) % n,
            (i + 2) % n
        ));
    }
    let counter_clockwise = turns[0].0 > 0.0;
    let total: f64 = turns.iter().map(|t| t.1).sum();
    if turns.iter().any(|t| (t.0 > 0.0) != counter_clockwise)
        || (total.abs() - std::f64::consts::TAU).abs() > 1e-6
    {
        return Err("the points do not form a convex polygon (listed in order around it)".into());
    }
    let mut ccw = points.to_vec();
    if !counter_clockwise {
        ccw.reverse();
    }
    ConvexPolygon::from_convex_polyline_unmodified(
        ccw.iter().map(|p| Vector::new(p[0], p[1])).collect(),
    )
    .ok_or_else(|| "the points do not form a convex polygon".to_owned())?;
    Ok(ccw)
}
