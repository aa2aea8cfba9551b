//! Head-to-panel contact geometry, in one place for both solvers.
//!
//! Two independent queries give the gap: [`gap`], the exact signed distance
//! of a circle to a convex polygon written here (what the analytic solver
//! and the samples use: about 7× cheaper than parry's GJK/EPA), and
//! [`parry_gap`], parry's `query::contact` on a `Ball` and a
//! `ConvexPolygon` (what the engine uses). The cross-check of the two
//! solvers then compares two contact detections that share no code; the
//! tests hold each against the other.
//!
//! # Conventions
//! - Everything is in **body 1's frame**: origin at the hip joint (body 1's
//!   CG), x forward, y up. Panels are fixed in it; the head moves.
//! - The head is a circle (a parry `Ball`) of `radius_m`, centred on body 3
//!   at `center_from_neck_m` from the neck joint.
//! - Each panel is a convex polygon (a parry `ConvexPolygon`), its points
//!   stored counter-clockwise.
//! - The **gap** is the signed distance between the head circle and a panel:
//!   > 0 separated, 0 touching, < 0 penetrating (minus the depth).
//! - The **normal** is a unit vector on the panel's surface pointing from the
//!   panel toward the head; the **contact point** is the closest point of the
//!   panel to the head's centre, on the panel's surface.
//! - The gap changes at the rate ġ = n · v, where v is the head centre's
//!   velocity relative to body 1; the **closing speed** is −n · v, positive
//!   while the head approaches the panel.

pub mod law;

use crate::model::{Model, State};
use rapier2d_f64::parry::math::{Pose, Vector};
use rapier2d_f64::parry::query;
use rapier2d_f64::parry::shape::{Ball, ConvexPolygon};
use serde::Serialize;

/// The head as a circle on body 3.
#[derive(Clone, Debug, PartialEq)]
pub struct Head {
    /// The head circle's radius \[m\].
    pub radius_m: f64,
    /// Along body 3 from the neck joint.
    pub center_from_neck_m: f64,
}

/// A convex panel fixed to body 1.
#[derive(Clone, Debug)]
pub struct Panel {
    /// The panel's name (`[[panel]] name`).
    pub name: String,
    /// Counter-clockwise.
    points: Vec<[f64; 2]>,
    /// Per edge i (point i to point i + 1): its unit outward normal, its
    /// vector and 1/|edge|², for [`gap`].
    edges: Vec<Edge>,
    shape: ConvexPolygon,
    /// A circle holding the polygon (centroid of the points, largest
    /// distance to one): a cheap lower bound of the gap far from the panel.
    bound: ([f64; 2], f64),
}

impl PartialEq for Panel {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name && self.points == other.points
    }
}

impl Panel {
    /// A panel from its points, in either winding; the error is the rule
    /// the points break.
    pub fn new(name: &str, points: &[[f64; 2]]) -> Result<Panel, String> {
        let ccw = crate::scenario::convex_counter_clockwise(points)?;
        let shape = ConvexPolygon::from_convex_polyline_unmodified(
            ccw.iter().map(|p| Vector::new(p[0], p[1])).collect(),
        )
        .ok_or_else(|| "the points do not form a convex polygon".to_owned())?;
        let n = ccw.len() as f64;
        let c = [
            ccw.iter().map(|p| p[0]).sum::<f64>() / n,
            ccw.iter().map(|p| p[1]).sum::<f64>() / n,
        ];
        let r = ccw
            .iter()
            .map(|p| (p[0] - c[0]).hypot(p[1] - c[1]))
            .fold(0.0, f64::max);
        let edges = (0..ccw.len())
            .map(|i| {
                let (a, b) = (ccw[i], ccw[(i + 1) % ccw.len()]);
                let e = [b[0] - a[0], b[1] - a[1]];
                let len = e[0].hypot(e[1]);
                Edge {
                    // counter-clockwise: the outside is on the right
                    normal: [e[1] / len, -e[0] / len],
                    vector: e,
                    inv_len_sq: 1.0 / (e[0] * e[0] + e[1] * e[1]),
                }
            })
            .collect();
        Ok(Panel {
            name: name.to_owned(),
            points: ccw,
            edges,
            shape,
            bound: (c, r),
        })
    }

    /// The points, counter-clockwise, in body 1's frame \[m\].
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// The feature of the panel nearest a centre outside it.
    pub fn feature(&self, center: [f64; 2]) -> Feature {
        let n = self.points.len();
        let mut best = (f64::INFINITY, Feature::Vertex(0));
        for i in 0..n {
            let (a, b) = (self.points[i], self.points[(i + 1) % n]);
            let e = [b[0] - a[0], b[1] - a[1]];
            let s = ((center[0] - a[0]) * e[0] + (center[1] - a[1]) * e[1])
                / (e[0] * e[0] + e[1] * e[1]);
            let (feature, p) = if s <= 0.0 {
                (Feature::Vertex(i), a)
            } else if s >= 1.0 {
                (Feature::Vertex((i + 1) % n), b)
            } else {
                (Feature::Edge(i), [a[0] + s * e[0], a[1] + s * e[1]])
            };
            let d = (center[0] - p[0]).hypot(center[1] - p[1]);
            if d < best.0 {
                best = (d, feature);
            }
        }
        best.1
    }

    /// How far `center` lies inside the region of points nearest to
    /// `feature` \[m\]: > 0 inside, 0 on its border, linear in `center`, so
    /// a solver can locate the crossing as an event. Returns the margin and
    /// the feature beyond the border it is nearest.
    pub fn feature_margin(&self, feature: Feature, center: [f64; 2]) -> (f64, Feature) {
        let n = self.points.len();
        let along = |from: [f64; 2], to: [f64; 2]| {
            // the centre's distance along from → to, from `from`
            let e = [to[0] - from[0], to[1] - from[1]];
            ((center[0] - from[0]) * e[0] + (center[1] - from[1]) * e[1]) / e[0].hypot(e[1])
        };
        match feature {
            Feature::Edge(i) => {
                let (a, b) = (self.points[i], self.points[(i + 1) % n]);
                let (to_a, to_b) = (along(a, b), along(b, a));
                if to_a <= to_b {
                    (to_a, Feature::Vertex(i))
                } else {
                    (to_b, Feature::Vertex((i + 1) % n))
                }
            }
            Feature::Vertex(i) => {
                let v = self.points[i];
                let (prev, next) = (self.points[(i + n - 1) % n], self.points[(i + 1) % n]);
                // beyond the end of the edge before it and of the edge after
                let (past_prev, past_next) = (
                    along(prev, v) - dist(prev, v),
                    along(next, v) - dist(next, v),
                );
                if past_prev <= past_next {
                    (past_prev, Feature::Edge((i + n - 1) % n))
                } else {
                    (past_next, Feature::Edge(i))
                }
            }
        }
    }
}

/// One edge of a panel, what the exact distance needs of it.
#[derive(Clone, Copy, Debug)]
struct Edge {
    normal: [f64; 2],
    vector: [f64; 2],
    inv_len_sq: f64,
}

/// The exact signed distance of a point to a convex polygon, and where it
/// is attained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointDistance {
    /// > 0 outside, ≤ 0 inside or on the boundary (minus the depth) \[m\].
    pub distance_m: f64,
    /// Unit normal from the polygon toward the point: outside, along the
    /// point minus its projection; inside or on the boundary, the outward
    /// normal of the nearest edge.
    pub normal: [f64; 2],
    /// The nearest point of the polygon's boundary \[m\].
    pub point_m: [f64; 2],
    /// The feature the nearest point lies on (an edge for a point inside).
    pub feature: Feature,
}

impl Panel {
    /// The exact signed distance of `p` to the panel. Inside (or on the
    /// boundary) the depth is the least distance to an edge's line, along
    /// its outward normal. Outside, the nearest point lies on an edge whose
    /// line has `p` on its outer side (at a corner, on one of its two edges:
    /// the two signed distances add up to |p − corner|·(1 + n₁·n₂) > 0), so
    /// only those edges are projected on: an edge's interior gives the
    /// signed distance to its line, a corner the distance to the corner.
    pub fn signed_distance(&self, p: [f64; 2]) -> PointDistance {
        let n = self.points.len();
        let (mut s_max, mut i_max) = (f64::NEG_INFINITY, 0);
        for (i, (a, e)) in self.points.iter().zip(&self.edges).enumerate() {
            let s = (p[0] - a[0]) * e.normal[0] + (p[1] - a[1]) * e.normal[1];
            if s > s_max {
                (s_max, i_max) = (s, i);
            }
        }
        if s_max <= 0.0 {
            let nm = self.edges[i_max].normal;
            return PointDistance {
                distance_m: s_max,
                normal: nm,
                point_m: [p[0] - s_max * nm[0], p[1] - s_max * nm[1]],
                feature: Feature::Edge(i_max),
            };
        }
        // (squared distance, feature, distance along the edge's normal)
        let mut best = (f64::INFINITY, Feature::Edge(i_max), s_max);
        for (i, (a, e)) in self.points.iter().zip(&self.edges).enumerate() {
            let d = [p[0] - a[0], p[1] - a[1]];
            let s = d[0] * e.normal[0] + d[1] * e.normal[1];
            if s <= 0.0 {
                continue;
            }
            let t = (d[0] * e.vector[0] + d[1] * e.vector[1]) * e.inv_len_sq;
            let (d2, feature) = if t <= 0.0 {
                (d[0] * d[0] + d[1] * d[1], Feature::Vertex(i))
            } else if t >= 1.0 {
                let j = (i + 1) % n;
                let b = self.points[j];
                let db = [p[0] - b[0], p[1] - b[1]];
                (db[0] * db[0] + db[1] * db[1], Feature::Vertex(j))
            } else {
                (s * s, Feature::Edge(i))
            };
            if d2 < best.0 {
                best = (d2, feature, s);
            }
        }
        match best.1 {
            Feature::Edge(i) => {
                let (s, nm) = (best.2, self.edges[i].normal);
                PointDistance {
                    distance_m: s,
                    normal: nm,
                    point_m: [p[0] - s * nm[0], p[1] - s * nm[1]],
                    feature: best.1,
                }
            }
            Feature::Vertex(j) => {
                let v = self.points[j];
                let d = [p[0] - v[0], p[1] - v[1]];
                let len = best.0.sqrt();
                PointDistance {
                    distance_m: len,
                    normal: [d[0] / len, d[1] / len],
                    point_m: v,
                    feature: best.1,
                }
            }
        }
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// A feature of a panel: edge i runs from point i to point i + 1. Where the
/// feature nearest the head's centre changes (from a face to a corner, say),
/// the gap's curvature jumps, and with it the contact force's rate of
/// turning: the solvers treat it as an event, like the law's switches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    /// Edge i, from point i to point i + 1.
    Edge(usize),
    /// Vertex (point) i, a corner.
    Vertex(usize),
}

/// The head and the panels it may hit.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactGeometry {
    /// The head circle.
    pub head: Head,
    /// The panels, in scenario order.
    pub panels: Vec<Panel>,
}

/// The signed gap between the head and one panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gap {
    /// Index of the panel in [`ContactGeometry::panels`].
    pub panel: usize,
    /// > 0 separated, < 0 penetrating \[m\].
    pub distance_m: f64,
    /// Unit normal from the panel toward the head.
    pub normal: [f64; 2],
    /// Closest point of the panel to the head's centre \[m\].
    pub point_m: [f64; 2],
}

impl Gap {
    /// ġ = n · v for the head centre's velocity v relative to body 1.
    pub fn rate_m_per_s(&self, velocity: [f64; 2]) -> f64 {
        self.normal[0] * velocity[0] + self.normal[1] * velocity[1]
    }
}

/// The gap between a head circle centred at `center` and `panel`, by the
/// exact signed distance ([`Panel::signed_distance`]).
#[inline]
pub fn gap(head: &Head, center: [f64; 2], panel: &Panel, index: usize) -> Gap {
    let d = panel.signed_distance(center);
    Gap {
        panel: index,
        distance_m: d.distance_m - head.radius_m,
        normal: d.normal,
        point_m: d.point_m,
    }
}

/// [`gap`] by parry's query (GJK, and EPA inside the panel): the engine's,
/// independent of the exact distance. A centre within f64's epsilon of the
/// boundary takes a normal parry guesses (the direction of the point from
/// the origin, not the edge's), and on an edge EPA may project it to a
/// corner (a depth of 0.5 at the middle of the unit square's bottom edge);
/// the exact distance gives the edge's normal and a depth of 0.
pub fn parry_gap(head: &Head, center: [f64; 2], panel: &Panel, index: usize) -> Gap {
    let ball = Ball::new(head.radius_m);
    // Shape 1 is the panel, shape 2 the ball: parry's `normal1` then points
    // from the panel toward the head, and `point1` lies on the panel. An
    // infinite prediction distance makes the query answer at any gap.
    let c = query::contact(
        &Pose::IDENTITY,
        &panel.shape,
        &Pose::translation(center[0], center[1]),
        &ball,
        f64::INFINITY,
    )
    .expect("ball against convex polygon is supported")
    .expect("an infinite prediction distance always gives a contact");
    Gap {
        panel: index,
        distance_m: c.dist,
        normal: [c.normal1.x, c.normal1.y],
        point_m: [c.point1.x, c.point1.y],
    }
}

impl ContactGeometry {
    /// A lower bound of the smallest gap, from the panels' bounding circles:
    /// where it is positive the head touches nothing, and no parry query is
    /// needed.
    pub fn gap_lower_bound_m(&self, center: [f64; 2]) -> f64 {
        self.panels
            .iter()
            .map(|p| (center[0] - p.bound.0[0]).hypot(center[1] - p.bound.0[1]) - p.bound.1)
            .fold(f64::INFINITY, f64::min)
            - self.head.radius_m
    }

    /// Whether [`gap_lower_bound_m`](Self::gap_lower_bound_m) shows the
    /// head clear of every panel, by squared distances (no square root):
    /// |c − centroid|² > (R + r)²·(1 + 1e-12), the factor keeping the test
    /// on the safe side of the squares' round-off.
    pub fn clear_of_every_bound(&self, center: [f64; 2]) -> bool {
        let r = self.head.radius_m;
        self.panels.iter().all(|p| {
            let (dx, dy) = (center[0] - p.bound.0[0], center[1] - p.bound.0[1]);
            let reach = p.bound.1 + r;
            dx * dx + dy * dy > reach * reach * (1.0 + 1e-12)
        })
    }

    /// The smallest gap where it may be small; where the bound shows the
    /// head far from every panel, that positive bound instead. Its sign is
    /// always the gap's, which is all an event function needs.
    pub fn clearance_m(&self, center: [f64; 2]) -> f64 {
        let bound = self.gap_lower_bound_m(center);
        if bound > 0.0 {
            bound
        } else {
            self.nearest(center).distance_m
        }
    }

    /// A lower bound of the gap to panel `i` from its bounding circle.
    fn panel_gap_lower_bound_m(&self, i: usize, center: [f64; 2]) -> f64 {
        let p = &self.panels[i];
        (center[0] - p.bound.0[0]).hypot(center[1] - p.bound.0[1]) - p.bound.1 - self.head.radius_m
    }

    /// [`clearance_m`](Self::clearance_m) for panel `i` alone: the gap to it
    /// where it may be small, else the positive bound; its sign is the gap's.
    pub fn panel_clearance_m(&self, i: usize, center: [f64; 2]) -> f64 {
        let bound = self.panel_gap_lower_bound_m(i, center);
        if bound > 0.0 {
            bound
        } else {
            self.gap_to(i, center).distance_m
        }
    }

    /// The gap between the head centred at `center` and panel `i`.
    pub fn gap_to(&self, i: usize, center: [f64; 2]) -> Gap {
        gap(&self.head, center, &self.panels[i], i)
    }

    /// The gaps to every panel, in panel order.
    pub fn gaps(&self, center: [f64; 2]) -> Vec<Gap> {
        (0..self.panels.len())
            .map(|i| self.gap_to(i, center))
            .collect()
    }

    /// [`gaps`](Self::gaps) by parry's query (the engine's).
    pub fn parry_gaps(&self, center: [f64; 2]) -> Vec<Gap> {
        self.panels
            .iter()
            .enumerate()
            .map(|(i, p)| parry_gap(&self.head, center, p, i))
            .collect()
    }

    /// [`nearest`](Self::nearest) by parry's query (the engine's).
    pub fn parry_nearest(&self, center: [f64; 2]) -> Gap {
        self.panels
            .iter()
            .enumerate()
            .map(|(i, p)| parry_gap(&self.head, center, p, i))
            .reduce(|a, b| if b.distance_m < a.distance_m { b } else { a })
            .expect("a contact geometry has at least one panel")
    }

    /// The panel nearest a centre and its feature nearest it: where a
    /// contact begins.
    pub fn nearest_feature(&self, center: [f64; 2]) -> (usize, Feature) {
        let panel = self.nearest(center).panel;
        (panel, self.panels[panel].feature(center))
    }

    /// The smallest gap over all panels (the first panel on ties).
    pub fn nearest(&self, center: [f64; 2]) -> Gap {
        self.panels
            .iter()
            .enumerate()
            .map(|(i, p)| gap(&self.head, center, p, i))
            .reduce(|a, b| if b.distance_m < a.distance_m { b } else { a })
            .expect("a contact geometry has at least one panel")
    }
}

/// The head's first contact with a panel, as both solvers report it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactEvent {
    /// The name of the panel touched.
    pub panel: String,
    /// The time of the contact \[s\].
    pub t_s: f64,
    /// Head centre relative to the hip, in body 1's frame.
    pub head_center_rel_m: [f64; 2],
    /// Head centre's velocity relative to body 1.
    pub head_velocity_rel_m_per_s: [f64; 2],
    /// The magnitude of `head_velocity_rel_m_per_s` \[m/s\].
    pub head_speed_rel_m_per_s: f64,
    /// −n · v: the normal approach speed, positive when approaching.
    pub closing_speed_m_per_s: f64,
    /// Closest point of the panel, on its surface.
    pub contact_point_m: [f64; 2],
    /// Unit normal from the panel toward the head.
    pub normal: [f64; 2],
    /// θ2 at the contact \[rad\], forward positive.
    pub theta2_rad: f64,
    /// θ3 at the contact \[rad\], forward positive.
    pub theta3_rad: f64,
}

/// The head's gap to the nearest panel at a state of the model.
pub fn head_gap(model: &Model, geometry: &ContactGeometry, state: &State) -> Gap {
    geometry.nearest(model.head_center_rel_m(state))
}

/// [`head_gap`] by parry's query (the engine's).
pub fn parry_head_gap(model: &Model, geometry: &ContactGeometry, state: &State) -> Gap {
    geometry.parry_nearest(model.head_center_rel_m(state))
}

impl ContactEvent {
    /// The contact as seen at `state`, the state at the contact time.
    pub fn at(model: &Model, geometry: &ContactGeometry, t_s: f64, state: &State) -> ContactEvent {
        let g = geometry.nearest(model.head_center_rel_m(state));
        Self::with_gap(model, geometry, t_s, state, g)
    }

    /// [`at`](Self::at) with the nearest panel's gap at `state` given (the
    /// engine's, by parry's query).
    pub fn with_gap(
        model: &Model,
        geometry: &ContactGeometry,
        t_s: f64,
        state: &State,
        g: Gap,
    ) -> ContactEvent {
        let center = model.head_center_rel_m(state);
        let velocity = model.head_center_velocity_rel_m_per_s(state);
        ContactEvent {
            panel: geometry.panels[g.panel].name.clone(),
            t_s,
            head_center_rel_m: center,
            head_velocity_rel_m_per_s: velocity,
            head_speed_rel_m_per_s: velocity[0].hypot(velocity[1]),
            closing_speed_m_per_s: -g.rate_m_per_s(velocity),
            contact_point_m: g.point_m,
            normal: g.normal,
            theta2_rad: state.theta2_rad,
            theta3_rad: state.theta3_rad,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: f64 = 1e-12;

    fn head(r: f64) -> Head {
        Head {
            radius_m: r,
            center_from_neck_m: 0.1,
        }
    }

    /// The square \[0, 1\] × \[0, 1\].
    fn square() -> Panel {
        Panel::new("sq", &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]).unwrap()
    }

    #[test]
    fn the_nearest_feature_and_the_margin_of_its_region() {
        // the unit square, counter-clockwise: edge 0 along y = 0, edge 3
        // along x = 0; vertex 0 at the origin
        let sq = square();
        assert_eq!(sq.feature([0.5, -0.3]), Feature::Edge(0));
        assert_eq!(sq.feature([-0.3, 0.5]), Feature::Edge(3));
        assert_eq!(sq.feature([-0.2, -0.1]), Feature::Vertex(0));
        assert_eq!(sq.feature([1.2, 1.1]), Feature::Vertex(2));
        // below edge 0, 0.2 from its left end: the margin is that distance,
        // and beyond it lies vertex 0
        let (m, beyond) = sq.feature_margin(Feature::Edge(0), [0.2, -0.5]);
        assert!((m - 0.2).abs() < TOL && beyond == Feature::Vertex(0));
        let (m, beyond) = sq.feature_margin(Feature::Edge(0), [0.9, -0.5]);
        assert!((m - 0.1).abs() < TOL && beyond == Feature::Vertex(1));
        // in vertex 0's region the margin is how far past both edges' ends
        // the centre lies; moving up past y = 0 it enters edge 3's region
        let (m, beyond) = sq.feature_margin(Feature::Vertex(0), [-0.5, -0.1]);
        assert!(
            (m - 0.1).abs() < TOL && beyond == Feature::Edge(3),
            "{m} {beyond:?}"
        );
        let (m, beyond) = sq.feature_margin(Feature::Vertex(0), [-0.1, -0.5]);
        assert!(
            (m - 0.1).abs() < TOL && beyond == Feature::Edge(0),
            "{m} {beyond:?}"
        );
        // the margin changes sign exactly where the nearest feature changes
        for x in [-0.7, -0.4, -0.1] {
            let centre = |y: f64| [x, y];
            let (inside, _) = sq.feature_margin(Feature::Edge(3), centre(0.01));
            let (outside, _) = sq.feature_margin(Feature::Edge(3), centre(-0.01));
            assert!(inside > 0.0 && outside < 0.0);
            assert_eq!(sq.feature(centre(-0.01)), Feature::Vertex(0));
        }
    }

    #[test]
    fn separated_head_has_the_positive_gap_and_outward_normal() {
        let g = gap(&head(0.1), [-0.5, 0.5], &square(), 0);
        assert!((g.distance_m - 0.4).abs() < TOL, "{g:?}");
        assert!((g.normal[0] + 1.0).abs() < TOL && g.normal[1].abs() < TOL);
        assert!(g.point_m[0].abs() < TOL && (g.point_m[1] - 0.5).abs() < TOL);
        // approaching along +x closes the gap
        assert!(g.rate_m_per_s([2.0, 0.0]) < 0.0);
    }

    #[test]
    fn touching_head_has_zero_gap() {
        let g = gap(&head(0.25), [0.5, 1.25], &square(), 0);
        assert!(g.distance_m.abs() < TOL, "{g:?}");
        assert!((g.normal[1] - 1.0).abs() < TOL);
    }

    #[test]
    fn penetrating_head_has_minus_the_depth() {
        // centre 0.05 outside the left face, radius 0.1: 0.05 deep
        let g = gap(&head(0.1), [-0.05, 0.5], &square(), 0);
        assert!((g.distance_m + 0.05).abs() < TOL, "{g:?}");
        assert!((g.normal[0] + 1.0).abs() < TOL);
        // centre inside the panel: depth = distance to the nearest face + radius
        let g = gap(&head(0.1), [0.2, 0.5], &square(), 0);
        assert!((g.distance_m + 0.3).abs() < TOL, "{g:?}");
        assert!(
            (g.normal[0] + 1.0).abs() < TOL,
            "normal still toward the head's side"
        );
    }

    #[test]
    fn corner_contact_points_along_the_diagonal() {
        let d = 0.3 / 2f64.sqrt();
        let g = gap(&head(0.1), [1.0 + d, 1.0 + d], &square(), 0);
        assert!((g.distance_m - 0.2).abs() < TOL, "{g:?}");
        let s = 1.0 / 2f64.sqrt();
        assert!((g.normal[0] - s).abs() < TOL && (g.normal[1] - s).abs() < TOL);
        assert!((g.point_m[0] - 1.0).abs() < TOL && (g.point_m[1] - 1.0).abs() < TOL);
    }

    #[test]
    fn both_argument_orders_agree() {
        // parry's query with the ball first: same distance, flipped normal
        let panel = square();
        let center = [1.3, 0.4];
        let ours = gap(&head(0.1), center, &panel, 0);
        let flipped = query::contact(
            &Pose::translation(center[0], center[1]),
            &Ball::new(0.1),
            &Pose::IDENTITY,
            &panel.shape,
            f64::INFINITY,
        )
        .unwrap()
        .unwrap();
        assert!((flipped.dist - ours.distance_m).abs() < TOL);
        assert!((flipped.normal2.x - ours.normal[0]).abs() < TOL);
        assert!((flipped.normal2.y - ours.normal[1]).abs() < TOL);
        assert!((flipped.point2.x - ours.point_m[0]).abs() < TOL);
    }

    #[test]
    fn clockwise_points_are_accepted_and_stored_counter_clockwise() {
        let cw = Panel::new("cw", &[[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]]).unwrap();
        let g = gap(&head(0.1), [-0.5, 0.5], &cw, 0);
        assert!((g.distance_m - 0.4).abs() < TOL);
        let p = cw.points();
        let area2: f64 = (0..4)
            .map(|i| p[i][0] * p[(i + 1) % 4][1] - p[(i + 1) % 4][0] * p[i][1])
            .sum();
        assert!(area2 > 0.0, "counter-clockwise");
    }

    #[test]
    fn bad_polygons_are_refused_with_the_rule() {
        let e = |pts: &[[f64; 2]]| Panel::new("p", pts).unwrap_err();
        assert!(e(&[[0.0, 0.0], [1.0, 0.0]]).contains("at least 3 points"));
        assert!(e(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).contains("same point"));
        assert!(
            e(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [2.0, 2.0], [0.0, 2.0]]).contains("convex")
        );
        assert!(e(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]]).contains("collinear"));
        assert!(e(&[[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]]).contains("not finite"));
        // a pentagram turns the same way at every point but twice round
        let star: Vec<[f64; 2]> = (0..5)
            .map(|k| {
                let a = std::f64::consts::TAU * (2 * k) as f64 / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        assert!(e(&star).contains("convex"));
    }

    #[test]
    fn the_bound_never_exceeds_the_gap() {
        let geometry = ContactGeometry {
            head: head(0.1),
            panels: vec![square()],
        };
        for center in [
            [-0.5, 0.5],
            [1.3, 1.3],
            [0.5, -2.0],
            [3.0, 0.2],
            [0.5, 1.05],
        ] {
            let exact = geometry.nearest(center).distance_m;
            let bound = geometry.gap_lower_bound_m(center);
            assert!(
                bound <= exact + 1e-15,
                "{center:?}: bound {bound} > gap {exact}"
            );
            if geometry.clear_of_every_bound(center) {
                assert!(bound > 0.0 && exact > 0.0, "{center:?}");
            }
            assert_eq!(geometry.clear_of_every_bound(center), bound > 1e-9);
            assert_eq!(geometry.clearance_m(center).signum(), exact.signum());
        }
    }

    /// A small xorshift generator: the same cases on every run.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    /// A convex polygon: `n` points on an ellipse of semi-axes `a`, `b`
    /// turned by `turn`, about `centre`, at sorted random angles.
    fn ellipse_polygon(rng: &mut Rng, n: usize, a: f64, b: f64, centre: [f64; 2]) -> Panel {
        loop {
            let turn = rng.range(0.0, std::f64::consts::TAU);
            let mut angles: Vec<f64> = (0..n)
                .map(|_| rng.range(0.0, std::f64::consts::TAU))
                .collect();
            angles.sort_by(f64::total_cmp);
            let points: Vec<[f64; 2]> = angles
                .iter()
                .map(|t| {
                    let (x, y) = (a * t.cos(), b * t.sin());
                    [
                        centre[0] + x * turn.cos() - y * turn.sin(),
                        centre[1] + x * turn.sin() + y * turn.cos(),
                    ]
                })
                .collect();
            // a draw with points too close or too nearly collinear is
            // refused by the scenario's rule: draw again
            if let Ok(p) = Panel::new("random", &points) {
                return p;
            }
        }
    }

    /// The polygon's size: what its coordinates' round-off scales with.
    fn extent(p: &Panel, c: [f64; 2], r: f64) -> f64 {
        p.points()
            .iter()
            .flatten()
            .chain(c.iter())
            .fold(r, |m, v| m.max(v.abs()))
    }

    /// The depth of `c` below each edge's line, sorted: inside, the two
    /// least tell whether the nearest edge is a near tie.
    fn edge_depths(p: &Panel, c: [f64; 2]) -> Vec<f64> {
        let mut d: Vec<f64> = p
            .edges
            .iter()
            .zip(p.points())
            .map(|(e, a)| -((c[0] - a[0]) * e.normal[0] + (c[1] - a[1]) * e.normal[1]))
            .collect();
        d.sort_by(f64::total_cmp);
        d
    }

    /// The exact distance against parry's query at `c`: the same gap
    /// within `ulps` units of round-off of the case's size, the same
    /// normal and closest point where the nearest feature is no near tie,
    /// and the same feature as [`Panel::feature`] (and parry's) outside.
    fn agrees_with_parry(p: &Panel, c: [f64; 2], r: f64, ulps: f64) {
        use rapier2d_f64::parry::query::PointQuery;
        use rapier2d_f64::parry::shape::FeatureId;
        let ours = gap(&head(r), c, p, 0);
        let theirs = parry_gap(&head(r), c, p, 0);
        let scale = extent(p, c, r);
        let tol = ulps * f64::EPSILON * scale;
        assert!(
            (ours.distance_m - theirs.distance_m).abs() <= tol,
            "{c:?} in {:?}: gap {} vs parry {} (tolerance {tol:e})",
            p.points(),
            ours.distance_m,
            theirs.distance_m
        );
        let exact = p.signed_distance(c);
        let inside = exact.distance_m <= 0.0;
        let depths = edge_depths(p, c);
        let tie = inside && depths[1] - depths[0] <= 1e-9 * scale;
        if !tie {
            // a normal's error is the distance's over the distance
            let ntol = 1e-9_f64.max(tol / exact.distance_m.abs().max(1e-300)) * 10.0;
            let dn = (ours.normal[0] - theirs.normal[0]).hypot(ours.normal[1] - theirs.normal[1]);
            assert!(
                dn <= ntol,
                "{c:?} in {:?}: normal {:?} vs parry {:?}",
                p.points(),
                ours.normal,
                theirs.normal
            );
            let dp = dist(ours.point_m, theirs.point_m);
            assert!(dp <= 1e-9 * scale, "{c:?}: point {dp:e} apart");
        }
        if !inside {
            assert_eq!(exact.feature, p.feature(c), "{c:?} in {:?}", p.points());
            // parry names a face when the direction is within 1° of its
            // normal: compare where that cone leaves no doubt
            let (proj, f) = p
                .shape
                .project_local_point_and_get_feature(Vector::new(c[0], c[1]));
            assert!(!proj.is_inside);
            let cos_1deg = (std::f64::consts::PI / 180.0).cos();
            let face_like = p.edges.iter().any(|e| {
                let dot = e.normal[0] * exact.normal[0] + e.normal[1] * exact.normal[1];
                (dot - cos_1deg).abs() < 1e-6
            });
            if !face_like {
                // parry's rule: the first face (in index order) within 1°
                // of the direction, else the corner the direction points
                // from (on a sliver two faces may be within 1°)
                let first_face = p.edges.iter().position(|e| {
                    e.normal[0] * exact.normal[0] + e.normal[1] * exact.normal[1] >= cos_1deg
                });
                let expected = match (first_face, exact.feature) {
                    (Some(i), _) | (None, Feature::Edge(i)) => FeatureId::Face(i as u32),
                    (None, Feature::Vertex(j)) => FeatureId::Vertex(j as u32),
                };
                assert_eq!(f, expected, "{c:?} in {:?}", p.points());
            }
        }
    }

    #[test]
    fn val_exact_distance_agrees_with_parry_on_random_cases() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for case in 0..3000 {
            let n = 3 + case % 6;
            let a = rng.range(0.05, 2.0);
            let b = a * rng.range(0.05, 1.0);
            let centre = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
            let p = ellipse_polygon(&mut rng, n, a, b, centre);
            let r = rng.range(0.01, 0.3);
            // inside, near the boundary and out to a few sizes away
            let reach = rng.range(0.0, 4.0) * a;
            let angle = rng.range(0.0, std::f64::consts::TAU);
            let c = [
                centre[0] + reach * angle.cos(),
                centre[1] + reach * angle.sin(),
            ];
            agrees_with_parry(&p, c, r, 16.0);
        }
    }

    #[test]
    fn val_exact_distance_agrees_with_parry_on_adversarial_cases() {
        let sq = square();
        let r = 0.1;
        // just off an edge, a corner, and inside near the centre and near
        // a face; on the diagonals, where two regions meet
        for c in [
            [0.5, -1e-9],
            [0.5, 1.0 + 1e-12],
            [-1e-9, -1e-9],
            [1.0 + 1e-7, 1.0 + 3e-7],
            [0.5, 0.5 + 1e-6],
            [0.2, 0.55],
            [0.999, 0.4],
            [1.5, 1.5],
            [-0.7, 1.7],
            [0.5, -1e-3],
        ] {
            agrees_with_parry(&sq, c, r, 16.0);
        }
        // far away: the exact distance is the closed form's to the last
        // bit or two, parry's GJK stops short of that (its own tolerance:
        // 1.25e-7 m at 1e6 m, 560 units of round-off), so it is held to
        // 1e-12 of the distance
        for (c, closed) in [
            ([1e3, 0.3], 1e3 - 1.0),
            ([0.5, -1e6], 1e6),
            ([-3e4, -4e4], 5e4),
            ([1.0 + 3e5, 1.0 + 4e5], 5e5),
        ] {
            let ours = gap(&head(r), c, &sq, 0).distance_m;
            assert!(
                (ours - (closed - r)).abs() <= 2.0 * f64::EPSILON * closed,
                "{c:?}"
            );
            let theirs = parry_gap(&head(r), c, &sq, 0).distance_m;
            assert!((ours - theirs).abs() <= 1e-12 * closed, "{c:?}: {theirs}");
            assert_eq!(sq.signed_distance(c).feature, sq.feature(c));
        }
        // very thin panels: a sliver triangle and a thin rotated ellipse
        let sliver = Panel::new("sliver", &[[0.0, 0.0], [1.0, 0.0], [0.5, 1e-6]]).unwrap();
        let mut rng = Rng(7);
        let thin = ellipse_polygon(&mut rng, 6, 1.0, 1e-5, [0.3, -0.2]);
        for p in [&sliver, &thin] {
            for _ in 0..500 {
                let c = [
                    rng.range(-1.5, 1.5),
                    rng.range(-0.5, 0.5) * rng.next().powi(6),
                ];
                agrees_with_parry(p, c, r, 16.0);
            }
        }
        // a head centre exactly on an edge or a corner: the gap is −r,
        // the normal the edge's (parry's query guesses a direction there:
        // the closed form is the reference)
        for (c, normal) in [
            ([0.5, 0.0], [0.0, -1.0]),
            ([1.0, 0.25], [1.0, 0.0]),
            ([0.0, 0.0], [0.0, -1.0]),
            ([1.0, 1.0], [1.0, 0.0]),
        ] {
            let g = gap(&head(r), c, &sq, 0);
            assert_eq!(g.distance_m, -r, "{c:?}");
            assert_eq!(g.normal, normal, "{c:?}");
            assert_eq!(g.point_m, c, "{c:?}");
            // (parry's query is no reference here: at [0.5, 0] its EPA
            // gives a depth of 0.5 to the corner [0, 0], and elsewhere on
            // the boundary the normal of the centre's direction from the
            // origin, e.g. [0.97, 0.24] at [1, 0.25])
        }
    }

    #[test]
    fn nearest_panel_wins() {
        let far = Panel::new("far", &[[5.0, 0.0], [6.0, 0.0], [6.0, 1.0]]).unwrap();
        let geometry = ContactGeometry {
            head: head(0.1),
            panels: vec![far, square()],
        };
        let g = geometry.nearest([-0.5, 0.5]);
        assert_eq!(g.panel, 1);
    }
}
