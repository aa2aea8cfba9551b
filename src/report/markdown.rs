//! The Markdown renderer of the report model: `report.md` and the step
//! summary for GitHub. Every text is escaped where it is written
//! ([`escape::markdown_text`], [`escape::markdown_cell`]), so a name from a
//! file renders as itself, whatever it holds.

use super::escape;
use super::model::{Block, Document, FigureBody, Section, Span, Table, Text, status_word};
use std::fmt::Write as _;

/// The file a check's or a comparison's Markdown report is written to.
pub const FILE: &str = "report.md";

/// `doc` as Markdown, its heading at `level` (1: `#`), its sections one
/// level below. Blocks are separated by a blank line, but a figure that
/// follows an image goes on the next line (images one per line).
pub fn render(doc: &Document, level: usize) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} {}",
        "#".repeat(level),
        escape::markdown_text(&doc.heading)
    );
    let mut previous: Option<&Block> = None;
    for block in &doc.blocks {
        block_text(&mut out, block, previous);
        previous = Some(block);
    }
    for section in &doc.sections {
        out.push('\n');
        let _ = writeln!(out, "{} {}", "#".repeat(level + 1), heading(section));
        let mut previous = None;
        for block in &section.blocks {
            block_text(&mut out, block, previous);
            previous = Some(block);
        }
    }
    let mut previous = None;
    for block in &doc.closing {
        block_text(&mut out, block, previous);
        previous = Some(block);
    }
    out
}

/// A section's heading, with its status after it: `good: pass`.
fn heading(section: &Section) -> String {
    let mut text = escape::markdown_text(&section.heading);
    if let Some(status) = section.status {
        text.push_str(": ");
        text.push_str(status_word(status));
    }
    text
}

fn is_image(block: Option<&Block>) -> bool {
    matches!(
        block,
        Some(Block::Figure(f)) if matches!(f.body, FigureBody::Svg(_))
    )
}

fn block_text(out: &mut String, block: &Block, previous: Option<&Block>) {
    if !(matches!(block, Block::Figure(_)) && is_image(previous)) {
        out.push('\n');
    }
    match block {
        Block::Paragraph(t) | Block::Note(t) | Block::Error(t) | Block::Headline(t) => {
            out.push_str(&inline(t));
            out.push('\n');
        }
        Block::Table(t) => out.push_str(&table(t)),
        Block::Failures(items) => {
            out.push_str("Failures:\n\n");
            for item in items {
                let _ = writeln!(out, "- {}", escape::markdown_text(item));
            }
        }
        Block::List(items) => {
            for item in items {
                let _ = writeln!(out, "- {}", escape::markdown_text(item));
            }
        }
        Block::Figure(f) => {
            let caption = escape::markdown_link_text(&f.caption);
            let url = escape::markdown_url(&f.file);
            match f.body {
                FigureBody::Svg(_) => {
                    let _ = writeln!(out, "![{caption}]({url})");
                }
                FigureBody::Animation { .. } => {
                    let _ = writeln!(
                        out,
                        "[{caption}]({url}) (the occupant moving, both solvers: in `{}`)",
                        super::html::FILE
                    );
                }
            }
        }
    }
}

/// Inline text: plain runs escaped, strong ones in `**`.
pub fn inline(text: &Text) -> String {
    let mut out = String::new();
    for (i, span) in text.0.iter().enumerate() {
        let escaped = |s: &str| {
            if i == 0 {
                escape::markdown_text(s)
            } else {
                escape::markdown_text_continued(s)
            }
        };
        match span {
            Span::Plain(s) => out.push_str(&escaped(s)),
            Span::Strong(s) => {
                out.push_str("**");
                out.push_str(&escape::markdown_text_continued(s));
                out.push_str("**");
            }
            Span::Code(s) => out.push_str(&code_span(s)),
        }
    }
    out
}

/// A code span that holds `text` whatever it is: fenced by one backtick
/// more than its longest run of them, padded when it starts or ends with
/// one; line breaks shown as spaces.
fn code_span(text: &str) -> String {
    let text: String = text
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    let longest = text.split(|c| c != '`').map(str::len).max().unwrap_or(0);
    let fence = "`".repeat(longest + 1);
    let pad = if text.starts_with('`') || text.ends_with('`') {
        " "
    } else {
        ""
    };
    format!("{fence}{pad}{text}{pad}{fence}")
}

/// A table: the header, the rule, a line per row; every cell escaped.
pub fn table(t: &Table) -> String {
    let mut out = String::new();
    out.push('|');
    for h in &t.header {
        let _ = write!(out, " {} |", escape::markdown_cell(h));
    }
    out.push('\n');
    out.push('|');
    for _ in &t.header {
        out.push_str("---|");
    }
    out.push('\n');
    for row in &t.rows {
        out.push('|');
        for c in row {
            let _ = write!(out, " {} |", escape::markdown_cell(&c.text));
        }
        out.push('\n');
    }
    out
}
