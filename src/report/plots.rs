//! Time-history figures as SVG (plotters): the paper's figs. 4–6 with the
//! engine over the analytic solver and the contact time marked, and one
//! difference plot per channel. They only read histories.

use crate::history::{Channel, Sample};
use plotters::prelude::*;

/// A figure of the paper and the channels it shows.
pub struct Figure {
    pub file: &'static str,
    pub title: &'static str,
    pub channels: &'static [Channel],
}

/// The paper's figs. 4–6.
pub const PAPER_FIGURES: [Figure; 7] = [
    Figure {
        file: "fig4_x1.svg",
        title: "Fig. 4a: displacement of body 1",
        channels: &[Channel::X1],
    },
    Figure {
        file: "fig4_v1.svg",
        title: "Fig. 4b: velocity of body 1",
        channels: &[Channel::V1],
    },
    Figure {
        file: "fig4_a1.svg",
        title: "Fig. 4c: acceleration of body 1",
        channels: &[Channel::A1],
    },
    Figure {
        file: "fig5_theta.svg",
        title: "Fig. 5a: angles",
        channels: &[Channel::Theta2, Channel::Theta3],
    },
    Figure {
        file: "fig5_omega.svg",
        title: "Fig. 5b: angular velocities",
        channels: &[Channel::Omega2, Channel::Omega3],
    },
    Figure {
        file: "fig5_eps.svg",
        title: "Fig. 5c: angular accelerations",
        channels: &[Channel::Eps2, Channel::Eps3],
    },
    Figure {
        file: "fig6_v_cg3_rel.svg",
        title: "Fig. 6: speed of CG3 relative to body 1",
        channels: &[Channel::VCg3Rel],
    },
];

/// The difference plot's file name for a channel.
pub fn difference_file(channel: Channel) -> String {
    format!("diff_{}.svg", channel.name())
}

/// A line to draw: label, points (t \[ms\], value), colour, dashed or not.
struct Line {
    label: String,
    points: Vec<(f64, f64)>,
    color: RGBColor,
    dashed: bool,
}

const COLORS: [RGBColor; 2] = [RGBColor(20, 60, 170), RGBColor(200, 60, 20)];
const ENGINE_SHADE: [RGBColor; 2] = [RGBColor(90, 170, 255), RGBColor(250, 150, 60)];

fn series(samples: &[Sample], channel: Channel) -> Vec<(f64, f64)> {
    samples
        .iter()
        .map(|s| (s.t_s * 1e3, s.value(channel)))
        .collect()
}

/// A tick label: 0 for round-off-sized values, plain decimals for
/// moderate magnitudes, else scientific.
fn tick_label(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span {
        return "0".to_owned();
    }
    let m = v.abs();
    if (1e-2..1e4).contains(&m) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_owned()
    } else {
        format!("{v:.2e}")
    }
}

/// The largest magnitude drawn: beyond it (and for NaN and infinities) a
/// point is left out, so the axes' arithmetic cannot overflow.
const DRAWABLE: f64 = 1e300;

fn drawable(&(t, y): &(f64, f64)) -> bool {
    t.abs() <= DRAWABLE && y.abs() <= DRAWABLE
}

/// A line's drawable stretches (split where points are left out), and how
/// many points were left out.
fn stretches(points: &[(f64, f64)]) -> (Vec<Vec<(f64, f64)>>, usize) {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    let mut left_out = 0;
    for p in points {
        if drawable(p) {
            out.last_mut().expect("one at least").push(*p);
        } else {
            left_out += 1;
            if !out.last().expect("one at least").is_empty() {
                out.push(Vec::new());
            }
        }
    }
    out.retain(|s| !s.is_empty());
    (out, left_out)
}

/// A time-history chart: lines over t in ms, a vertical mark at `marker`.
/// Points that are not finite (or beyond ±1e300) are not drawn: the line
/// breaks there, and its legend says how many were left out. Never panics
/// on the values; an error only when there is no time span to draw.
fn chart(
    title: &str,
    y_label: &str,
    lines: &[Line],
    marker: Option<(f64, &str)>,
) -> Result<String, String> {
    let all = lines
        .iter()
        .flat_map(|l| l.points.iter())
        .filter(|p| drawable(p));
    let (mut t0, mut t1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(t, y) in all {
        t0 = t0.min(t);
        t1 = t1.max(t);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !t0.is_finite() || t1 <= t0 {
        return Err(format!("{title}: no data to plot"));
    }
    if y1 <= y0 {
        // one level (or none drawable): a band around it
        if !y0.is_finite() {
            (y0, y1) = (0.0, 0.0);
        }
        let pad = y0.abs().max(1e-12) * 0.1;
        y0 -= pad;
        y1 += pad;
    }
    let pad = 0.05 * (y1 - y0);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let marker = marker.filter(|(t, _)| (t * 1e3).abs() <= DRAWABLE);
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (720, 400)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let mut c = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(e)?;
        let span = y1 - y0;
        let label = move |v: &f64| tick_label(*v, span);
        c.configure_mesh()
            .x_desc("t [ms]")
            .y_desc(y_label)
            .y_label_formatter(&label)
            .draw()
            .map_err(e)?;
        if let Some((t, label)) = marker {
            let color = RGBColor(120, 120, 120);
            c.draw_series(DashedLineSeries::new(
                vec![(t * 1e3, y0), (t * 1e3, y1)],
                6,
                4,
                color.stroke_width(1),
            ))
            .map_err(e)?
            .label(label.to_owned())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
        for line in lines {
            let color = line.color;
            let style = color.stroke_width(2);
            let (parts, left_out) = stretches(&line.points);
            let label = if left_out == 0 {
                line.label.clone()
            } else {
                format!(
                    "{} ({left_out} of {} samples not drawn: not finite or beyond ±1e300)",
                    line.label,
                    line.points.len()
                )
            };
            // the legend entry goes with the first stretch (an empty one
            // when nothing is drawable)
            let parts = if parts.is_empty() {
                vec![Vec::new()]
            } else {
                parts
            };
            for (k, part) in parts.into_iter().enumerate() {
                let drawn = if line.dashed {
                    c.draw_series(DashedLineSeries::new(part, 5, 4, style))
                } else {
                    c.draw_series(LineSeries::new(part, style))
                }
                .map_err(e)?;
                if k == 0 {
                    drawn.label(label.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
                }
            }
        }
        c.configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok(text)
}

fn marker_label(contact_s: Option<f64>) -> Option<(f64, String)> {
    contact_s.map(|t| (t, format!("contact at {:.3} ms", t * 1e3)))
}

/// A paper figure: analytic solid, engine dashed on top.
pub fn paper_figure(
    figure: &Figure,
    analytic: &[Sample],
    engine: &[Sample],
    contact_s: Option<f64>,
) -> Result<String, String> {
    let mut lines = Vec::new();
    for (k, &channel) in figure.channels.iter().enumerate() {
        lines.push(Line {
            label: format!("{} analytic", channel.name()),
            points: series(analytic, channel),
            color: COLORS[k % 2],
            dashed: false,
        });
        lines.push(Line {
            label: format!("{} engine", channel.name()),
            points: series(engine, channel),
            color: ENGINE_SHADE[k % 2],
            dashed: true,
        });
    }
    let units: Vec<&str> = figure.channels.iter().map(|c| c.unit()).collect();
    let marker = marker_label(contact_s);
    chart(
        figure.title,
        &format!("[{}]", units[0]),
        &lines,
        marker.as_ref().map(|(t, l)| (*t, l.as_str())),
    )
}

/// Engine − analytic of one channel over the times both have.
pub fn difference_figure(
    channel: Channel,
    analytic: &[Sample],
    engine: &[Sample],
    contact_s: Option<f64>,
) -> Result<String, String> {
    let points = analytic
        .iter()
        .zip(engine)
        .map(|(a, e)| (a.t_s * 1e3, e.value(channel) - a.value(channel)))
        .collect();
    let marker = marker_label(contact_s);
    chart(
        &format!("{}: engine − analytic", channel.name()),
        &format!("difference [{}]", channel.unit()),
        &[Line {
            label: format!("{} engine − analytic", channel.name()),
            points,
            color: COLORS[0],
            dashed: false,
        }],
        marker.as_ref().map(|(t, l)| (*t, l.as_str())),
    )
}

/// Reference and candidate of any named series (for `occupant compare`).
pub fn pair_figure(
    name: &str,
    times_s: &[f64],
    reference: &[f64],
    candidate: &[f64],
) -> Result<String, String> {
    let pts = |v: &[f64]| times_s.iter().zip(v).map(|(t, y)| (t * 1e3, *y)).collect();
    chart(
        name,
        name,
        &[
            Line {
                label: "reference".into(),
                points: pts(reference),
                color: COLORS[0],
                dashed: false,
            },
            Line {
                label: "candidate".into(),
                points: pts(candidate),
                color: ENGINE_SHADE[1],
                dashed: true,
            },
        ],
        None,
    )
}

/// The head-acceleration figure's file name.
pub const HEAD_FIGURE: &str = "head_acceleration.svg";

/// The CFC 1000 resultant head acceleration of both solvers, with each
/// solver's HIC15 and HIC36 windows and the FMVSS 208 limits in the legend.
pub fn head_acceleration_figure(
    analytic: &[(f64, f64)],
    engine: &[(f64, f64)],
    a: &crate::injury::InjuryFigures,
    e: &crate::injury::InjuryFigures,
) -> Result<String, String> {
    let ms = |v: &[(f64, f64)]| v.iter().map(|(t, y)| (t * 1e3, *y)).collect::<Vec<_>>();
    let peak = analytic
        .iter()
        .chain(engine)
        .map(|p| p.1)
        .fold(0.0f64, f64::max);
    let window = |t1: f64, t2: f64, label: String, color: RGBColor| Line {
        label,
        points: vec![
            (t1 * 1e3, 0.0),
            (t1 * 1e3, peak),
            (t2 * 1e3, peak),
            (t2 * 1e3, 0.0),
        ],
        color,
        dashed: true,
    };
    let grey = RGBColor(120, 120, 120);
    let lines = vec![
        Line {
            label: "analytic (CFC 1000)".into(),
            points: ms(analytic),
            color: COLORS[0],
            dashed: false,
        },
        Line {
            label: "engine (CFC 1000)".into(),
            points: ms(engine),
            color: ENGINE_SHADE[1],
            dashed: true,
        },
        window(
            a.head.hic15_t1_s,
            a.head.hic15_t2_s,
            format!(
                "HIC15 window: {:.0} analytic, {:.0} engine (limit {:.0})",
                a.head.hic15, e.head.hic15, a.hic15_limit
            ),
            grey,
        ),
        window(
            a.head.hic36_t1_s,
            a.head.hic36_t2_s,
            format!(
                "HIC36 window: {:.0} analytic, {:.0} engine (limit {:.0})",
                a.head.hic36, e.head.hic36, a.hic36_limit
            ),
            RGBColor(60, 160, 60),
        ),
    ];
    chart("Head-centre acceleration, resultant", "[g]", &lines, None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regress_non_finite_and_huge_values_are_left_out_not_a_panic() {
        let times: Vec<f64> = (0..50).map(|k| k as f64 * 1e-3).collect();
        let smooth: Vec<f64> = times.iter().map(|t| (t * 20.0).sin()).collect();
        let mut holes = smooth.clone();
        holes[3] = f64::NAN;
        holes[10] = f64::INFINITY;
        holes[11] = f64::NEG_INFINITY;
        holes[20] = 1e308;
        let tiny: Vec<f64> = (0..50).map(|k| 1e-320 * f64::from(k % 2)).collect();
        let extremes: Vec<f64> = (0..50)
            .map(|k| if k % 2 == 0 { 1e300 } else { -1e300 })
            .collect();
        for (name, candidate) in [
            ("holes", holes.clone()),
            // plotters panicked on a line of NaN only (check: exit 101)
            ("all NaN", vec![f64::NAN; 50]),
            // and never returned from ±1e308 (its axis span overflows)
            (
                "huge",
                (0..50)
                    .map(|k| if k % 2 == 0 { 1e308 } else { -1e308 })
                    .collect(),
            ),
            ("tiny", tiny),
            ("extremes", extremes),
            ("constant", vec![-100.0; 50]),
        ] {
            let svg = pair_figure(name, &times, &smooth, &candidate)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(svg.contains("<svg"), "{name}");
        }
        let svg = pair_figure("holes", &times, &smooth, &holes).unwrap();
        assert!(
            svg.contains("candidate (4 of 50 samples not drawn: not finite or beyond ±1e300)"),
            "the legend says what was left out"
        );
        // a history with NaN in it draws (check once panicked here)
        let samples: Vec<Sample> = times
            .iter()
            .map(|&t| Sample {
                t_s: t,
                state: crate::model::State {
                    theta2_rad: if t > 0.02 { f64::NAN } else { t },
                    ..Default::default()
                },
                accelerations: Default::default(),
                v_cg3_rel_m_per_s: 0.0,
                energy_j: f64::NAN,
                head_accel_m_per_s2: [0.0; 2],
                penetration_m: 0.0,
                contact_force_n: 0.0,
                pulse_work_j: 0.0,
            })
            .collect();
        for figure in &PAPER_FIGURES {
            paper_figure(figure, &samples, &samples, Some(0.01)).unwrap();
        }
        difference_figure(Channel::Theta2, &samples, &samples, None).unwrap();
        // no time span at all is an error, not a panic
        assert!(pair_figure("one", &[0.0], &[1.0], &[1.0]).is_err());
        assert!(pair_figure("none", &[f64::NAN, f64::NAN], &[1.0, 2.0], &[1.0, 2.0]).is_err());
    }
}
