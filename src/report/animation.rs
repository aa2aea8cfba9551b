//! The occupant moving, for `report.html`: the poses of both solvers over
//! time (decimated to at most [`MAX_FRAMES`]), the model's geometry, the
//! panels and the contacts, as a compact JSON (`animation.json` in the
//! case's folder), and the inline SVG, slider and script that play it.
//! Positions are computed here by the model (one description for both
//! solvers and the page); the script only draws them.

use crate::history::Sample;
use crate::model::Model;
use crate::model::contact::ContactEvent;
use maud::{Markup, PreEscaped, html};
use serde::{Deserialize, Serialize};

/// The file a checked case writes its animation to.
pub const ANIMATION_FILE: &str = "animation.json";

/// At most this many frames: enough to scrub smoothly, small enough to
/// embed.
pub const MAX_FRAMES: usize = 200;

/// One solver's pose at one time, in body 1's frame (hip joint at the
/// origin, x forward, y up), metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// The frame's time \[s\].
    pub t_s: f64,
    /// θ2 \[rad\], forward positive.
    pub theta2_rad: f64,
    /// θ3 \[rad\], forward positive.
    pub theta3_rad: f64,
    /// The neck joint (the top of body 2) \[m\].
    pub neck_m: [f64; 2],
    /// The head circle's centre \[m\].
    pub head_center_m: [f64; 2],
    /// The top of body 3 \[m\].
    pub head_top_m: [f64; 2],
}

/// A panel as drawn: its name and its outline's points in body 1's frame \[m\].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PanelShape {
    /// The panel's name.
    pub name: String,
    /// The panel's corners (x, y) \[m\].
    pub points_m: Vec<[f64; 2]>,
}

/// A head–panel contact as marked on the animation: the panel, when \[s\] and
/// where in body 1's frame \[m\].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactMark {
    /// The name of the panel touched.
    pub panel: String,
    /// The time of the contact \[s\].
    pub t_s: f64,
    /// The contact point, on the panel's surface \[m\].
    pub point_m: [f64; 2],
}

/// Everything the page needs to draw a case's occupant moving.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Animation {
    /// l2, body 2's length \[m\].
    pub torso_length_m: f64,
    /// l3, body 3's length \[m\].
    pub head_length_m: f64,
    /// `None` without a head circle (no panels).
    pub head_radius_m: Option<f64>,
    /// The head centre's distance from the neck along body 3 \[m\]; `None`
    /// without a head circle.
    pub head_center_from_neck_m: Option<f64>,
    /// The panels to draw.
    pub panels: Vec<PanelShape>,
    /// The analytic solver's frames, in time order.
    pub analytic: Vec<Frame>,
    /// The engine's frames, in time order.
    pub engine: Vec<Frame>,
    /// The analytic solver's first contact, if any.
    pub analytic_contact: Option<ContactMark>,
    /// The engine's first contact, if any.
    pub engine_contact: Option<ContactMark>,
}

fn round(x: f64) -> f64 {
    // 1 µm and 1 µrad: far below a pixel, and a compact file
    (x * 1e6).round() / 1e6
}

fn pt(p: [f64; 2]) -> [f64; 2] {
    [round(p[0]), round(p[1])]
}

/// Every `stride`-th sample and the last, at most [`MAX_FRAMES`].
fn frames(model: &Model, history: &[Sample]) -> Vec<Frame> {
    let stride = history.len().div_ceil(MAX_FRAMES - 1).max(1);
    let l3 = model.head.length_m;
    let mut out: Vec<Frame> = history
        .iter()
        .enumerate()
        .filter(|(k, _)| k % stride == 0 || *k + 1 == history.len())
        .map(|(_, s)| Frame {
            t_s: s.t_s,
            theta2_rad: round(s.state.theta2_rad),
            theta3_rad: round(s.state.theta3_rad),
            neck_m: pt(model.neck_rel_m(&s.state)),
            head_center_m: pt(model.head_center_rel_m(&s.state)),
            head_top_m: pt(model.head_point_rel_m(&s.state, l3)),
        })
        .collect();
    out.dedup_by(|a, b| a.t_s == b.t_s);
    out
}

impl Animation {
    /// The animation of a run: the model's geometry, each solver's poses at its
    /// samples and the first contacts (analytic, engine).
    pub fn new(
        model: &Model,
        analytic: &[Sample],
        engine: &[Sample],
        contacts: (Option<&ContactEvent>, Option<&ContactEvent>),
    ) -> Animation {
        let mark = |c: Option<&ContactEvent>| {
            c.map(|c| ContactMark {
                panel: c.panel.clone(),
                t_s: c.t_s,
                point_m: pt(c.contact_point_m),
            })
        };
        let geometry = model.contact.as_ref();
        Animation {
            torso_length_m: model.torso.length_m,
            head_length_m: model.head.length_m,
            head_radius_m: geometry.map(|g| g.head.radius_m),
            head_center_from_neck_m: geometry.map(|g| g.head.center_from_neck_m),
            panels: geometry
                .map(|g| {
                    g.panels
                        .iter()
                        .map(|p| PanelShape {
                            name: p.name.clone(),
                            points_m: p.points().to_vec(),
                        })
                        .collect()
                })
                .unwrap_or_default(),
            analytic: frames(model, analytic),
            engine: frames(model, engine),
            analytic_contact: mark(contacts.0),
            engine_contact: mark(contacts.1),
        }
    }

    /// The animation as one line of JSON, newline-terminated.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("animation serializes") + "\n"
    }

    /// Reads an animation written by [`Animation::to_json`]; the error is the
    /// parser's message.
    pub fn from_json(text: &str) -> Result<Animation, String> {
        serde_json::from_str(text).map_err(|e| e.to_string())
    }

    /// The extent of everything drawn, with a margin: (x0, x1, y0, y1).
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let r = self.head_radius_m.unwrap_or(0.0);
        let mut b = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut extend = |p: [f64; 2], pad: f64| {
            b = (
                b.0.min(p[0] - pad),
                b.1.max(p[0] + pad),
                b.2.min(p[1] - pad),
                b.3.max(p[1] + pad),
            );
        };
        for f in self.analytic.iter().chain(&self.engine) {
            extend(f.neck_m, 0.0);
            extend(f.head_top_m, 0.0);
            extend(f.head_center_m, r);
        }
        for p in &self.panels {
            p.points_m.iter().for_each(|q| extend(*q, 0.0));
        }
        let m = 0.05;
        (b.0 - m, b.1 + m, b.2 - m, b.3 + m)
    }
}

/// The script that plays every animation of the page: the slider picks a
/// frame, the poses of both solvers are redrawn, and a cursor moves to the
/// same time on the case's time-history figures (`line.time-cursor`, put
/// there by the figures). `#frame=K` in the address starts every slider at
/// frame K, as if it had been moved there (what a headless test uses).
pub const SCRIPT: &str = r#"<script>
(function () {
  function pts(a) { return a.map(function (p) { return p[0] + ',' + (-p[1]); }).join(' '); }
  function setup(box) {
    var data = JSON.parse(box.querySelector('script.animation-data').textContent);
    var slider = box.querySelector('input.animation-slider');
    var label = box.querySelector('.animation-time');
    var section = box.closest('section') || document;
    var cursors = section.querySelectorAll('line.time-cursor');
    function draw(solver, frames, k) {
      var f = frames[Math.min(k, frames.length - 1)];
      var g = box.querySelector('g.' + solver);
      if (!f || !g) { return; }
      g.querySelector('polyline').setAttribute('points', pts([[0, 0], f.neck_m, f.head_top_m]));
      var c = g.querySelector('circle');
      if (c) { c.setAttribute('cx', f.head_center_m[0]); c.setAttribute('cy', -f.head_center_m[1]); }
      g.setAttribute('data-t-s', String(f.t_s));
    }
    function show(k) {
      var f = data.analytic[Math.min(k, data.analytic.length - 1)];
      draw('analytic', data.analytic, k);
      draw('engine', data.engine, k);
      var t = f.t_s;
      label.textContent = 't = ' + (t * 1e3).toFixed(2) + ' ms';
      [['analytic', data.analytic_contact], ['engine', data.engine_contact]].forEach(function (p) {
        var m = box.querySelector('circle.contact-' + p[0]);
        if (m) { m.setAttribute('visibility', p[1] && t >= p[1].t_s ? 'visible' : 'hidden'); }
      });
      cursors.forEach(function (line) {
        var t0 = +line.getAttribute('data-t0-ms'), t1 = +line.getAttribute('data-t1-ms');
        var x0 = +line.getAttribute('data-x0-px'), x1 = +line.getAttribute('data-x1-px');
        var x = x0 + (t * 1e3 - t0) / (t1 - t0) * (x1 - x0);
        x = Math.max(x0, Math.min(x1, x));
        line.setAttribute('x1', x.toFixed(1));
        line.setAttribute('x2', x.toFixed(1));
        line.setAttribute('visibility', 'visible');
      });
      box.setAttribute('data-frame', String(k));
    }
    slider.addEventListener('input', function () { show(+slider.value); });
    var m = /frame=(\d+)/.exec(location.hash);
    if (m) { slider.value = m[1]; slider.dispatchEvent(new Event('input')); } else { show(0); }
  }
  window.addEventListener('load', function () {
    document.querySelectorAll('div.animation').forEach(setup);
  });
})();
</script>
"#;

/// The case's animation as inline HTML: an SVG of the panels, the two
/// occupants (analytic solid, engine dashed) and the contact points, a
/// slider, and the data. `id` tells cases apart.
pub fn html(animation: &Animation, id: &str) -> Markup {
    let (x0, x1, y0, y1) = animation.bounds();
    let (w, h) = (x1 - x0, y1 - y0);
    let px_w = 720.0;
    let px_h = (px_w * h / w).clamp(200.0, 900.0);
    const PANEL_COLORS: [&str; 3] = ["#c81e1e", "#dc7800", "#8c28a0"];
    let solvers = [
        ("analytic", "#143caa", None, &animation.analytic_contact),
        (
            "engine",
            "#f09632",
            Some("0.012 0.008"),
            &animation.engine_contact,
        ),
    ];
    let contact_text = |name: &str, m: &Option<ContactMark>| match m {
        Some(m) => format!("{name}: contact with {} at {:.3} ms", m.panel, m.t_s * 1e3),
        None => format!("{name}: no contact"),
    };
    let frames = animation.analytic.len().max(1);
    // JSON inside <script>: a `<` only ever stands in a string, where
    // `\u003c` means the same, so nothing in the data can end the script
    let data = animation.to_json().trim_end().replace('<', "\\u003c");
    html! {
        div class="animation" id=(format!("animation-{id}")) {
            "\n"
            p {
                "The occupant moving: analytic solid, engine dashed; "
                (contact_text("analytic", &animation.analytic_contact)) "; "
                (contact_text("engine", &animation.engine_contact))
                ". The slider moves a cursor on this case's figures."
            }
            "\n"
            svg xmlns="http://www.w3.org/2000/svg" class="animation-view"
                width=(format!("{px_w:.0}")) height=(format!("{px_h:.0}"))
                viewBox=(format!("{x0:.4} {:.4} {w:.4} {h:.4}", -y1))
                preserveAspectRatio="xMidYMid meet" {
                "\n"
                rect x=(format!("{x0:.4}")) y=(format!("{:.4}", -y1)) width=(format!("{w:.4}"))
                    height=(format!("{h:.4}")) fill="white" stroke="#999" stroke-width="0.002" {}
                "\n"
                @for (i, p) in animation.panels.iter().enumerate() {
                    @let color = PANEL_COLORS[i % PANEL_COLORS.len()];
                    @let points = p.points_m.iter().map(|q| format!("{},{}", q[0], -q[1])).collect::<Vec<_>>().join(" ");
                    polygon class="panel" points=(points) fill=(color) fill-opacity="0.25"
                        stroke=(color) stroke-width="0.004" {
                        title { "panel " (p.name) }
                    }
                    "\n"
                }
                @for (solver, color, dash, _) in &solvers {
                    g class=(solver) {
                        polyline points="0,0" fill="none" stroke=(color) stroke-width="0.008"
                            stroke-dasharray=[dash] {}
                        @if let Some(r) = animation.head_radius_m {
                            circle cx="0" cy="0" r=(r) fill="none" stroke=(color)
                                stroke-width="0.004" stroke-dasharray=[dash] {}
                        }
                    }
                    "\n"
                }
                @for (solver, color, _, mark) in &solvers {
                    @if let Some(m) = mark {
                        circle class=(format!("contact-{solver}")) cx=(m.point_m[0])
                            cy=(-m.point_m[1]) r="0.012" fill=(color) stroke="black"
                            stroke-width="0.002" visibility="hidden" {
                            title { (solver) " contact with " (m.panel) " at " (format!("{:.3}", m.t_s * 1e3)) " ms" }
                        }
                        "\n"
                    }
                }
            }
            "\n"
            p {
                input type="range" class="animation-slider" min="0" max=(frames - 1) value="0"
                    step="1" aria-label="time";
                " "
                span class="animation-time" {}
            }
            "\n"
            script type="application/json" class="animation-data" { (PreEscaped(data)) }
            "\n"
        }
        "\n"
    }
}
