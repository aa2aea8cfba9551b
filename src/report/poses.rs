//! `poses.svg`, the paper's fig. 3: the occupant's segments and head circle
//! at six equal intervals up to the contact (or the end of the run), with the
//! panels, in body 1's frame (origin at the hip joint, x forward, y up).
//!
//! The poses are the run's own states (the analytic solver's when it ran,
//! else the engine's), at its written samples nearest those times, kept
//! while the run streams by ([`StateTrace`]): never a second run.

use crate::model::{Model, State};
use crate::report::plots::{LegendEntry, draw_legend};
use crate::simulate::StateTrace;
use plotters::prelude::*;

/// Number of equal intervals drawn: 7 poses, from t = 0 to the last time.
pub const INTERVALS: usize = 6;

/// One drawn pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// The pose's time \[s\].
    pub t_s: f64,
    /// The model's state then.
    pub state: State,
}

/// The poses up to `t_last_s`, from a run's own states: for each time
/// i·t_last/6, i = 0…6, the state of the run's written sample nearest it at
/// or before `t_last_s` (a sample drawn once when two times share it). A
/// history of up to [`TRACE_CAPACITY`](crate::simulate::TRACE_CAPACITY)
/// samples offers every sample; a longer one every `stride`-th.
pub fn poses(trace: &StateTrace, t_last_s: f64) -> Vec<Pose> {
    let mut poses: Vec<Pose> = Vec::new();
    for i in 0..=INTERVALS {
        let t = t_last_s * i as f64 / INTERVALS as f64;
        if let Some((t_s, state)) = trace.nearest(t, t_last_s)
            && poses.last().is_none_or(|p| p.t_s != *t_s)
        {
            poses.push(Pose {
                t_s: *t_s,
                state: *state,
            });
        }
    }
    poses
}

/// [`poses`] up to a contact, the last one at the contact itself: its time
/// and the angles the solver found there (fig. 3 ends "at the contact
/// moment with the IP"), not the written sample just before it. Without a
/// contact, [`poses`] up to `t_last_s`.
pub fn poses_to_contact(
    trace: &StateTrace,
    t_last_s: f64,
    contact: Option<&crate::model::contact::ContactEvent>,
) -> Vec<Pose> {
    let mut poses = poses(trace, t_last_s);
    if let (Some(c), Some(last)) = (contact, poses.last_mut())
        && last.t_s < c.t_s
    {
        *last = Pose {
            t_s: c.t_s,
            state: State {
                theta2_rad: c.theta2_rad,
                theta3_rad: c.theta3_rad,
                ..last.state
            },
        };
    }
    poses
}

/// Points of a circle, as a closed polyline.
fn circle(center: [f64; 2], r: f64) -> Vec<(f64, f64)> {
    (0..=72)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 72.0;
            (center[0] + r * a.cos(), center[1] + r * a.sin())
        })
        .collect()
}

/// The SVG text of the figure; `title` says what ends the poses.
pub fn svg(model: &Model, poses: &[Pose], title: &str) -> Result<String, String> {
    let head = model.contact.as_ref().map(|c| &c.head);
    let l3 = model.head.length_m;
    let mut segments = Vec::new();
    let mut bounds = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut extend = |p: (f64, f64)| {
        bounds = (
            bounds.0.min(p.0),
            bounds.1.max(p.0),
            bounds.2.min(p.1),
            bounds.3.max(p.1),
        );
    };
    for pose in poses {
        let neck = model.neck_rel_m(&pose.state);
        let top = model.head_point_rel_m(&pose.state, l3);
        let line = vec![(0.0, 0.0), (neck[0], neck[1]), (top[0], top[1])];
        line.iter().for_each(|p| extend(*p));
        let ring = head.map(|h| {
            let c = model.head_center_rel_m(&pose.state);
            circle(c, h.radius_m).iter().for_each(|p| extend(*p));
            (c, h.radius_m)
        });
        segments.push((pose.t_s, line, ring));
    }
    let panels: Vec<(String, Vec<(f64, f64)>)> = model
        .contact
        .iter()
        .flat_map(|c| &c.panels)
        .map(|p| {
            let pts: Vec<(f64, f64)> = p.points().iter().map(|q| (q[0], q[1])).collect();
            pts.iter().for_each(|q| extend(*q));
            (p.name.clone(), pts)
        })
        .collect();
    // Equal scales on both axes, with a margin.
    let margin = 0.05;
    let (x0, x1) = (bounds.0 - margin, bounds.1 + margin);
    let (y0, y1) = (bounds.2 - margin, bounds.3 + margin);
    let plot_w = 760.0;
    let plot_h = (plot_w * (y1 - y0) / (x1 - x0)).clamp(200.0, 1200.0);
    let plot_size = ((plot_w + 90.0) as u32, (plot_h + 110.0) as u32);
    let entries = panels.len() + segments.len();
    let size = (
        plot_size.0,
        plot_size.1 + crate::report::plots::legend_height(entries),
    );
    let mut legend = Vec::new();

    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (plot, strip) = root.split_vertically(plot_size.1);
        let mut chart = ChartBuilder::on(&plot)
            .caption(title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("x [m], forward from the hip joint (body 1's frame)")
            .y_desc("y [m], up")
            .draw()
            .map_err(e)?;
        const PANEL_COLORS: [RGBColor; 3] = [
            RGBColor(200, 30, 30),
            RGBColor(220, 120, 0),
            RGBColor(140, 40, 160),
        ];
        for (i, (name, pts)) in panels.iter().enumerate() {
            let color = PANEL_COLORS[i % PANEL_COLORS.len()];
            chart
                .draw_series(std::iter::once(Polygon::new(pts.clone(), color.mix(0.25))))
                .map_err(e)?;
            let mut outline = pts.clone();
            outline.push(pts[0]);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    outline,
                    color.stroke_width(2),
                )))
                .map_err(e)?;
            legend.push(LegendEntry {
                label: format!("panel {name}"),
                color,
                width: 2,
                dashed: false,
                filled: true,
            });
        }
        let n = segments.len().max(2) - 1;
        for (k, (t, line, ring)) in segments.into_iter().enumerate() {
            let line_joints = [line[0], line[1]]; // hip and neck
            // from light to dark blue as time goes on
            let f = k as f64 / n as f64;
            let mix = |light: f64, dark: f64| (light + f * (dark - light)).round() as u8;
            let color = RGBColor(mix(160.0, 10.0), mix(190.0, 30.0), mix(235.0, 110.0));
            chart
                .draw_series(LineSeries::new(line, color.stroke_width(3)))
                .map_err(e)?;
            legend.push(LegendEntry {
                label: format!("t = {:.2} ms", t * 1e3),
                color,
                width: 3,
                dashed: false,
                filled: false,
            });
            chart
                .draw_series(
                    line_joints
                        .iter()
                        .map(|p| Circle::new(*p, 3, color.filled())),
                )
                .map_err(e)?;
            if let Some((center, r)) = ring {
                // a true SVG circle (a polyline on plotters' whole pixels
                // showed its facets), its radius in pixels on the equal
                // scales
                let c = chart.backend_coord(&(center[0], center[1]));
                let edge = chart.backend_coord(&(center[0] + r, center[1]));
                let radius = (edge.0 - c.0).unsigned_abs().max(1);
                plot.draw(&Circle::new(c, radius, color.stroke_width(1)))
                    .map_err(e)?;
            }
        }
        draw_legend(&strip, &legend)?;
        root.present().map_err(e)?;
    }
    Ok(text)
}
