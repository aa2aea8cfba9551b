//! Time-history figures as SVG (plotters): the paper's figs. 4–6 with the
//! engine over the analytic solver and the contact time marked, and one
//! difference plot per channel. They only read histories.

use crate::history::{Channel, Sample};
use plotters::prelude::*;

/// A figure of the paper and the channels it shows.
pub struct Figure {
    /// The SVG file's name.
    pub file: &'static str,
    /// The figure's title.
    pub title: &'static str,
    /// The channels it plots.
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
/// moderate magnitudes, else scientific; with as many digits as the tick
/// spacing (about a tenth of `span`) needs, so neighbouring ticks never
/// print alike (an energy of 1.2143e5 J varying by 100 J once gave five
/// ticks labelled `1.21e5`).
fn tick_label(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span {
        return "0".to_owned();
    }
    let m = v.abs();
    let step = (span / 10.0).max(f64::MIN_POSITIVE);
    let step_exp = step.log10().floor() as i32;
    if (1e-2..1e4).contains(&m) {
        let decimals = (1 - step_exp).clamp(0, 12) as usize;
        let s = format!("{v:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.')
        } else {
            &s
        };
        s.to_owned()
    } else {
        let digits = (m.log10().floor() as i32 - step_exp + 1).clamp(2, 12) as usize;
        format!("{v:.digits$e}")
    }
}

/// One legend entry: drawn in a strip below the plot area, so it never
/// covers data; a dashed line's entry is dashed too.
pub(crate) struct LegendEntry {
    pub label: String,
    pub color: RGBColor,
    pub width: u32,
    pub dashed: bool,
    /// A filled swatch (a panel) instead of a line.
    pub filled: bool,
}

/// The height of a legend strip of `n` entries, in pixels.
pub(crate) fn legend_height(n: usize) -> u32 {
    12 + 18 * n as u32
}

/// Draws `entries` one per row into `area` (the strip below the chart).
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[LegendEntry],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let x = 80;
    for (i, entry) in entries.iter().enumerate() {
        let y = 12 + 18 * i as i32;
        let style = entry.color.stroke_width(entry.width);
        if entry.filled {
            area.draw(&Rectangle::new(
                [(x, y - 5), (x + 24, y + 5)],
                entry.color.mix(0.4).filled(),
            ))
            .map_err(e)?;
        } else if entry.dashed {
            // the lines' own pattern: 5 px drawn, 4 px gap
            for k in 0..3 {
                let a = x + 9 * k;
                area.draw(&PathElement::new(vec![(a, y), (a + 5, y)], style))
                    .map_err(e)?;
            }
        } else {
            area.draw(&PathElement::new(vec![(x, y), (x + 24, y)], style))
                .map_err(e)?;
        }
        area.draw(&Text::new(
            entry.label.clone(),
            (x + 34, y - 7),
            ("sans-serif", 13).into_font().color(&BLACK),
        ))
        .map_err(e)?;
    }
    Ok(())
}

/// The largest magnitude drawn: beyond it (and for NaN and infinities) a
/// point is left out, so the axes' arithmetic cannot overflow.
const DRAWABLE: f64 = 1e300;

fn drawable(&(t, y): &(f64, f64)) -> bool {
    t.abs() <= DRAWABLE && y.abs() <= DRAWABLE
}

/// Columns of time a dense line is reduced to (see [`decimated`]).
const DECIMATE_COLUMNS: usize = 1000;

/// A stretch of more than four points a column is drawn as, in each of
/// [`DECIMATE_COLUMNS`] columns of the time span, its first, lowest,
/// highest and last point in time order: every peak is still drawn, and a
/// figure's size no longer grows with the samples (a noisy 300 000-sample
/// channel gave a 427 MB SVG). Points in time order.
fn decimated(part: Vec<(f64, f64)>, t0: f64, t1: f64) -> Vec<(f64, f64)> {
    if part.len() <= 4 * DECIMATE_COLUMNS || t1 <= t0 {
        return part;
    }
    let last = (DECIMATE_COLUMNS - 1) as f64;
    let column =
        |t: f64| ((t - t0) / (t1 - t0) * DECIMATE_COLUMNS as f64).clamp(0.0, last) as usize;
    let mut out = Vec::with_capacity(4 * DECIMATE_COLUMNS);
    let mut i = 0;
    while i < part.len() {
        let c = column(part[i].0);
        let n = part[i..].iter().take_while(|p| column(p.0) == c).count();
        let bucket = &part[i..i + n];
        let by_y = |a: &&(f64, f64), b: &&(f64, f64)| a.1.total_cmp(&b.1);
        let lo = bucket
            .iter()
            .enumerate()
            .min_by(|a, b| by_y(&a.1, &b.1))
            .map_or(0, |x| x.0);
        let hi = bucket
            .iter()
            .enumerate()
            .max_by(|a, b| by_y(&a.1, &b.1))
            .map_or(0, |x| x.0);
        let mut keep = [0, lo, hi, n - 1];
        keep.sort_unstable();
        out.extend(
            keep.iter()
                .enumerate()
                .filter(|(k, v)| *k == 0 || keep[k - 1] != **v)
                .map(|(_, &v)| bucket[v]),
        );
        i += n;
    }
    out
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
    let mut legend = Vec::new();
    let cursor;
    let mut text = String::new();
    {
        let entries = lines.len() + usize::from(marker.is_some());
        let root = SVGBackend::with_string(&mut text, (720, 400 + legend_height(entries)))
            .into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (plot, strip) = root.split_vertically(400);
        let mut c = ChartBuilder::on(&plot)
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
            .map_err(e)?;
            legend.push(LegendEntry {
                label: label.to_owned(),
                color,
                width: 1,
                dashed: true,
                filled: false,
            });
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
            let dense = parts.iter().any(|p| p.len() > 4 * DECIMATE_COLUMNS);
            let label = if dense {
                // a dashed envelope would be dashes by the million
                format!("{label} (dense: its envelope, solid)")
            } else {
                label
            };
            for part in parts {
                let part = decimated(part, t0, t1);
                if line.dashed && !dense {
                    c.draw_series(DashedLineSeries::new(part, 5, 4, style))
                } else {
                    c.draw_series(LineSeries::new(part, style))
                }
                .map_err(e)?;
            }
            legend.push(LegendEntry {
                label,
                color,
                width: 2,
                dashed: line.dashed && !dense,
                filled: false,
            });
        }
        draw_legend(&strip, &legend)?;
        cursor = c.plotting_area().get_pixel_range();
        root.present().map_err(e)?;
    }
    // A hidden time cursor, with the map from t to pixels, for the page
    // that shows the figure (report.html's animation moves it).
    let (xs, ys) = cursor;
    if let Some(end) = text.rfind("</svg>") {
        text.insert_str(
            end,
            &format!(
                "<line class=\"time-cursor\" data-t0-ms=\"{t0}\" data-t1-ms=\"{t1}\" data-x0-px=\"{}\" data-x1-px=\"{}\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#d00\" stroke-width=\"1.5\" visibility=\"hidden\"/>\n",
                xs.start, xs.end, xs.start, ys.start, xs.start, ys.end
            ),
        );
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
    let points: Vec<(f64, f64)> = points;
    if !points.is_empty() && points.iter().all(|&(_, d)| d == 0.0) {
        return identical_figure(channel, points.len());
    }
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

/// What an identical pair gets instead of a plot of zeros (whose axes,
/// padded around 0, once read ±1e-13): a figure that says so.
pub const IDENTICAL: &str = "identical";

fn identical_figure(channel: Channel, samples: usize) -> Result<String, String> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (720, 160)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let title = format!("{}: engine − analytic", channel.name());
        root.draw(&Text::new(title, (20, 20), ("sans-serif", 16)))
            .map_err(e)?;
        let body = format!(
            "{IDENTICAL}: the engine and the analytic solver agree exactly at all {samples} samples (difference 0 throughout)"
        );
        root.draw(&Text::new(body, (20, 80), ("sans-serif", 14)))
            .map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok(text)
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

    /// Regression: compare/energy_j.svg labelled all five y ticks `1.21e5`.
    #[test]
    fn regress_neighbouring_tick_labels_differ() {
        for (lo, hi) in [
            (121_410.0, 121_432.0),
            (0.5, 0.5001),
            (-3e-7, 2e-7),
            (14.0, 15.0),
        ] {
            let span = hi - lo;
            let labels: Vec<String> = (0..=5)
                .map(|k| tick_label(lo + span * k as f64 / 5.0, span))
                .collect();
            for pair in labels.windows(2) {
                assert_ne!(pair[0], pair[1], "{lo}..{hi}: {labels:?}");
            }
        }
    }

    /// Regression: a channel zero in both solvers got a plot of zeros with
    /// ±1e-13 axes; the dashed engine line had a solid legend entry; the
    /// legend covered the data.
    #[test]
    fn regress_identical_channels_say_so_and_legends_sit_below_the_plot() {
        let samples: Vec<Sample> = (0..50)
            .map(|k| Sample {
                t_s: k as f64 * 1e-3,
                state: crate::model::State {
                    theta2_rad: k as f64 * 1e-2,
                    ..Default::default()
                },
                accelerations: Default::default(),
                v_cg3_rel_m_per_s: 0.0,
                energy_j: 0.0,
                head_accel_m_per_s2: [0.0; 2],
                penetration_m: 0.0,
                contact_force_n: 0.0,
                chest_accel_m_per_s2: [0.0; 2],
                neck_force_n: [0.0; 2],
                neck_axial_shear_n: [0.0; 2],
                neck_moment_n_m: 0.0,
                head_excursion_x_m: 0.0,
                pulse_work_j: 0.0,
                damped_j: 0.0,
            })
            .collect();
        let same = difference_figure(Channel::Penetration, &samples, &samples, None).unwrap();
        assert!(same.contains(IDENTICAL), "{same}");
        assert!(!same.contains("e-13"), "no axes of round-off");
        let svg = paper_figure(&PAPER_FIGURES[3], &samples, &samples, None).unwrap();
        // the legend strip is below the 400 px plot: its text sits lower
        let legend_y: Vec<i32> = svg
            .match_indices("engine\n</text>")
            .filter_map(|(i, _)| {
                let tag = &svg[svg[..i].rfind("<text").unwrap()..i];
                tag.split("y=\"").nth(1)?.split('"').next()?.parse().ok()
            })
            .collect();
        assert!(
            !legend_y.is_empty() && legend_y.iter().all(|y| *y > 400),
            "{legend_y:?}"
        );
        // a dashed entry: three 5 px strokes per engine line in the strip
        let short_strokes = svg.matches("<polyline").count();
        assert!(short_strokes >= 6, "dashed legend entries drawn as dashes");
    }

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
                chest_accel_m_per_s2: [0.0; 2],
                neck_force_n: [0.0; 2],
                neck_axial_shear_n: [0.0; 2],
                neck_moment_n_m: 0.0,
                head_excursion_x_m: 0.0,
                pulse_work_j: 0.0,
                damped_j: 0.0,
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
