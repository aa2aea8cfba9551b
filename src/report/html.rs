//! The HTML renderer of the report model: `report.html`, self-contained
//! (style, scripts and figures inline; nothing fetched). Written with maud,
//! which escapes every text and attribute value it is given; the only
//! markup passed through as it is are this module's style sheets and
//! scripts, and the SVG figures this tool drew ([`FigureBody::Svg`]). A
//! cell's CSS class comes from its [`CellStatus`].

use super::model::{
    Align, Block, Cell, CellStatus, Document, DocumentKind, Figure, FigureBody, Section, Span,
    Table, Text, status_word,
};
use maud::{DOCTYPE, Markup, PreEscaped, html};

/// The file an HTML report is written to (a check's, a comparison's, a
/// sweep's).
pub const FILE: &str = "report.html";

/// The verdicts' style sheet.
const VERDICTS_STYLE: &str = "\nbody { font-family: sans-serif; margin: 2em; }\ntable { border-collapse: collapse; margin: 1em 0; font-size: 0.85em; }\nth, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }\nth { background: #eee; }\ntd.fail, td.error { color: #b00; font-weight: bold; }\ntd.pass { color: #070; }\np.error { color: #b00; }\nfigure { display: inline-block; margin: 0.5em; }\nfigure svg { max-width: 720px; height: auto; }\ndiv.animation svg { max-width: 720px; height: auto; border: 1px solid #ddd; }\ninput.animation-slider { width: 600px; }\n";

/// A sweep's style sheet.
const SWEEP_STYLE: &str = "\nbody { font-family: sans-serif; margin: 2em; }\ntable { border-collapse: collapse; margin: 1em 0; font-size: 0.85em; }\nth, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }\nth { background: #eee; }\ntd.top { background: #fde68a; font-weight: bold; }\np.headline { font-size: 1.2em; }\nfigure { display: inline-block; margin: 0.5em; }\nfigure svg { max-width: 560px; height: auto; }\n";

/// Marks `<body data-figures="N" data-figures-rendered="M">` once the page
/// has loaded: the figures the browser laid out with a non-empty box (what
/// a headless browser test reads back). No network, no external script.
const RENDER_CHECK: &str = "<script>\nwindow.addEventListener('load', function () {\n  var figures = document.querySelectorAll('figure svg');\n  var rendered = 0;\n  figures.forEach(function (svg) {\n    var box = svg.getBoundingClientRect();\n    var drawn = svg.querySelectorAll('polyline, path, line, polygon, circle, rect').length;\n    if (box.width > 0 && box.height > 0 && drawn > 0) { rendered += 1; }\n  });\n  document.body.setAttribute('data-figures', String(figures.length));\n  document.body.setAttribute('data-figures-rendered', String(rendered));\n});\n</script>\n";

/// `doc` as one HTML page.
pub fn render(doc: &Document) -> String {
    let style = match doc.kind {
        DocumentKind::Verdicts => VERDICTS_STYLE,
        DocumentKind::Sweep => SWEEP_STYLE,
    };
    let page = html! {
        (DOCTYPE) "\n"
        html lang="en" {
            "\n"
            head {
                "\n"
                meta charset="utf-8";
                "\n"
                title { (doc.title) }
                "\n"
                style { (PreEscaped(style)) }
                "\n"
            }
            "\n"
            body {
                "\n"
                h1 { (doc.heading) }
                "\n"
                @for block in &doc.blocks { (block_html(block)) }
                @for section in &doc.sections { (section_html(section)) }
                @for block in &doc.closing { (block_html(block)) }
                @if doc.kind == DocumentKind::Verdicts {
                    (PreEscaped(RENDER_CHECK))
                    (PreEscaped(super::animation::SCRIPT))
                }
            }
            "\n"
        }
        "\n"
    };
    page.into_string()
}

fn section_html(section: &Section) -> Markup {
    let heading = match section.status {
        Some(status) => format!("{}: {}", section.heading, status_word(status)),
        None => section.heading.clone(),
    };
    html! {
        @if let Some(id) = &section.id {
            section class="case" {
                "\n"
                h2 id=(id) { (heading) }
                "\n"
                @for block in &section.blocks { (block_html(block)) }
            }
            "\n"
        } @else {
            h2 { (heading) }
            "\n"
            @for block in &section.blocks { (block_html(block)) }
        }
    }
}

fn block_html(block: &Block) -> Markup {
    html! {
        @match block {
            Block::Paragraph(t) => { p { (inline(t)) } "\n" }
            Block::Note(t) => { p class="coverage" { (inline(t)) } "\n" }
            Block::Error(t) => { p class="error" { (inline(t)) } "\n" }
            Block::Headline(t) => { p class="headline" { (inline(t)) } "\n" }
            Block::Table(t) => { (table(t)) }
            Block::Failures(items) => { (list(items, Some("failures"))) }
            Block::List(items) => { (list(items, None)) }
            Block::Figure(f) => { (figure(f)) }
        }
    }
}

/// Inline text: plain runs, strong ones in `<b>`.
fn inline(text: &Text) -> Markup {
    html! {
        @for span in &text.0 {
            @match span {
                Span::Plain(s) => { (s) }
                Span::Strong(s) => { b { (s) } }
                Span::Code(s) => { code { (s) } }
            }
        }
    }
}

fn list(items: &[String], class: Option<&str>) -> Markup {
    html! {
        ul class=[class] {
            "\n"
            @for item in items { li { (item) } "\n" }
        }
        "\n"
    }
}

/// A cell's CSS class, from its status alone.
fn class(status: Option<CellStatus>) -> Option<&'static str> {
    status.map(|s| match s {
        CellStatus::Pass => "pass",
        CellStatus::Fail => "fail",
        CellStatus::Error => "error",
        CellStatus::Top => "top",
    })
}

fn cell(c: &Cell) -> Markup {
    let style = (c.align == Align::Left).then_some("text-align:left");
    html! { td class=[class(c.status)] style=[style] { (c.text) } }
}

fn table(t: &Table) -> Markup {
    html! {
        table {
            "\n"
            tr { @for h in &t.header { th { (h) } } }
            "\n"
            @for row in &t.rows {
                tr { @for c in row { (cell(c)) } }
                "\n"
            }
        }
        "\n"
    }
}

fn figure(f: &Figure) -> Markup {
    match &f.body {
        FigureBody::Svg(svg) => html! {
            // the SVG is this tool's drawing (plotters escapes its text)
            figure data-file=(f.file) { (PreEscaped(svg)) figcaption { (f.caption) } }
            "\n"
        },
        FigureBody::Animation { animation, id } => super::animation::html(animation, id),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::model::Text;

    #[test]
    fn a_sweep_page_escapes_keys_messages_and_captions() {
        let hostile = "<script>x</script> \" onload=\"y";
        let doc = Document {
            title: format!("occupant sweep {hostile}"),
            heading: format!("Sweep {hostile}"),
            kind: DocumentKind::Sweep,
            blocks: vec![Block::Headline(
                Text::default()
                    .strong(hostile)
                    .and(" is driven most by ")
                    .strong("k"),
            )],
            sections: vec![Section {
                heading: "Failed runs".into(),
                status: None,
                id: None,
                blocks: vec![
                    Block::Table(Table {
                        header: vec!["run".into(), hostile.into()],
                        rows: vec![vec![
                            Cell::new("1"),
                            Cell::new(hostile).left().marked(CellStatus::Top),
                        ]],
                    }),
                    Block::Figure(Figure {
                        file: format!("figures/{hostile}"),
                        caption: hostile.into(),
                        body: FigureBody::Svg("<svg></svg>".into()),
                    }),
                ],
            }],
            closing: vec![],
        };
        let page = render(&doc);
        let e = "&lt;script&gt;x&lt;/script&gt; &quot; onload=&quot;y";
        assert_eq!(page.matches("<script").count(), 0, "{page}");
        for what in [
            format!("<title>occupant sweep {e}</title>"),
            format!("<h1>Sweep {e}</h1>"),
            format!("<p class=\"headline\"><b>{e}</b> is driven most by <b>k</b></p>"),
            format!("<th>{e}</th>"),
            format!("<td class=\"top\" style=\"text-align:left\">{e}</td>"),
            format!("<figure data-file=\"figures/{e}\"><svg></svg><figcaption>{e}</figcaption>"),
        ] {
            assert!(page.contains(&what), "{what} not in {page}");
        }
    }
}
