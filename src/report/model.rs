//! The report model: what a report says, typed, before any format. `check`,
//! `compare` and `sweep` fill it once; [`markdown`](super::markdown),
//! [`html`](super::html), [`junit`](super::junit) and [`json`](super::json)
//! render it. Text in the model is plain text (never markup): each
//! renderer escapes it for its format, and a cell's look (the CSS class of
//! `report.html`) comes from its [`CellStatus`], never from its text.

use super::animation::Animation;
use crate::compare::outcome::Status;

/// One report of a command: the document people read (`report.md`,
/// `report.html`), the test suites CI reads (`junit.xml`), and the record
/// of every figure (`summary.json`, any [`serde::Serialize`] value).
#[derive(Clone, Debug)]
pub struct Report<R> {
    /// What `report.md` and `report.html` show.
    pub document: Document,
    /// What `junit.xml` holds.
    pub tests: TestSuites,
    /// What `summary.json` holds.
    pub record: R,
}

/// A document: a title, a heading, blocks before the sections, then the
/// sections in order.
#[derive(Clone, Debug)]
pub struct Document {
    /// The page's title (HTML `<title>`).
    pub title: String,
    /// The top heading (`# …` in Markdown, `<h1>` in HTML).
    pub heading: String,
    /// Which page this is, for its look: the style sheet and the scripts
    /// of `report.html`.
    pub kind: DocumentKind,
    /// What comes before the first section (a summary table, a headline).
    pub blocks: Vec<Block>,
    /// The sections, in order (a check's cases, in the order given).
    pub sections: Vec<Section>,
    /// What comes after the last section.
    pub closing: Vec<Block>,
}

/// The kinds of page, each with its own look in HTML.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DocumentKind {
    /// A check's or a comparison's verdicts, one section per case.
    Verdicts,
    /// A sweep's parameters, sensitivity and figures.
    Sweep,
}

/// A section: a heading, and when the section is a judged case, its
/// status (shown after the heading: `good: pass`).
#[derive(Clone, Debug)]
pub struct Section {
    /// The heading's text, without the status.
    pub heading: String,
    /// The case's status, shown after the heading.
    pub status: Option<Status>,
    /// An anchor: the section is one case (`<section class="case">` with
    /// `<h2 id="…">` in HTML).
    pub id: Option<String>,
    /// The section's blocks, in order.
    pub blocks: Vec<Block>,
}

/// One block of a document.
#[derive(Clone, Debug)]
pub enum Block {
    /// A paragraph.
    Paragraph(Text),
    /// A remark on what was compared or how (the span compared, the span
    /// rated): a paragraph of its own class in HTML.
    Note(Text),
    /// What stopped a case: a paragraph shown as an error.
    Error(Text),
    /// A sentence to read first (a sweep's "X is driven most by Y").
    Headline(Text),
    /// A table of typed cells.
    Table(Table),
    /// Every failure of a case ("Failures:" and a list in Markdown).
    Failures(Vec<String>),
    /// A plain bulleted list.
    List(Vec<String>),
    /// A figure: inline in HTML, linked in Markdown.
    Figure(Figure),
}

/// Inline text: plain runs, some of them strong or code.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Text(pub Vec<Span>);

/// A run of inline text.
#[derive(Clone, Debug, PartialEq)]
pub enum Span {
    /// As it is.
    Plain(String),
    /// Emphasized (`**…**` in Markdown, `<b>` in HTML).
    Strong(String),
    /// A name to type as it is: a file, a key (`` `…` `` in Markdown,
    /// `<code>` in HTML).
    Code(String),
}

impl Text {
    /// Text of one plain run.
    pub fn plain(text: impl Into<String>) -> Text {
        Text(vec![Span::Plain(text.into())])
    }

    /// This text and then a plain run.
    pub fn and(mut self, text: impl Into<String>) -> Text {
        self.0.push(Span::Plain(text.into()));
        self
    }

    /// This text and then a strong run.
    pub fn strong(mut self, text: impl Into<String>) -> Text {
        self.0.push(Span::Strong(text.into()));
        self
    }

    /// This text and then a code run.
    pub fn code(mut self, text: impl Into<String>) -> Text {
        self.0.push(Span::Code(text.into()));
        self
    }
}

impl From<String> for Text {
    fn from(text: String) -> Text {
        Text::plain(text)
    }
}

impl From<&str> for Text {
    fn from(text: &str) -> Text {
        Text::plain(text)
    }
}

/// A table: a header row and rows of cells.
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// The column headings.
    pub header: Vec<String>,
    /// The rows, each a cell per column.
    pub rows: Vec<Vec<Cell>>,
}

/// One cell: its text, its status (what it is marked as), and how it is
/// aligned in HTML.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Plain text (escaped by each renderer).
    pub text: String,
    /// What the cell is marked as, if anything.
    pub status: Option<CellStatus>,
    /// How the cell is aligned.
    pub align: Align,
}

impl Cell {
    /// A number or a short value, unmarked, aligned as the table's default
    /// (right in HTML).
    pub fn new(text: impl Into<String>) -> Cell {
        Cell {
            text: text.into(),
            status: None,
            align: Align::Default,
        }
    }

    /// A verdict: its word (`pass`, `FAIL`, `ERROR`) marked by its status.
    pub fn verdict(status: Status) -> Cell {
        Cell {
            text: status_word(status).to_owned(),
            status: Some(status.into()),
            align: Align::Default,
        }
    }

    /// This cell marked as `status`.
    pub fn marked(mut self, status: CellStatus) -> Cell {
        self.status = Some(status);
        self
    }

    /// This cell aligned left (text rather than a number).
    pub fn left(mut self) -> Cell {
        self.align = Align::Left;
        self
    }
}

/// What a cell is marked as; `report.html` gives it a CSS class by this.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellStatus {
    /// Within tolerance (`td.pass`).
    Pass,
    /// Out of tolerance (`td.fail`).
    Fail,
    /// Did not run to a verdict (`td.error`).
    Error,
    /// The largest of its row (a sweep's most influential parameter,
    /// `td.top`).
    Top,
}

impl From<Status> for CellStatus {
    fn from(status: Status) -> CellStatus {
        match status {
            Status::Pass => CellStatus::Pass,
            Status::Fail => CellStatus::Fail,
            Status::Error => CellStatus::Error,
        }
    }
}

/// How a cell is aligned in HTML.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// The style sheet's (numbers: right).
    Default,
    /// Text.
    Left,
}

/// A figure: where its file is, relative to the report, its caption, and
/// what `report.html` shows inline.
#[derive(Clone, Debug)]
pub struct Figure {
    /// The file, relative to the report's folder (`paper/fig4_x1.svg`).
    pub file: String,
    /// The caption (the file's name).
    pub caption: String,
    /// What it shows.
    pub body: FigureBody,
}

/// What a figure shows in `report.html`.
#[derive(Clone, Debug)]
pub enum FigureBody {
    /// An SVG written by this tool (plotters' output), inlined as it is.
    Svg(String),
    /// The occupant moving: played in HTML; a link in Markdown. `id`
    /// tells the animations of a page apart.
    Animation {
        /// The poses and the geometry.
        animation: Box<Animation>,
        /// The case's name.
        id: String,
    },
}

/// As the tables and headings show a status.
pub fn status_word(status: Status) -> &'static str {
    match status {
        Status::Pass => "pass",
        Status::Fail => "FAIL",
        Status::Error => "ERROR",
    }
}

/// JUnit's view: a test suite per case.
#[derive(Clone, Debug)]
pub struct TestSuites {
    /// The report's title (`occupant check`).
    pub name: String,
    /// A suite per case, in order.
    pub suites: Vec<TestSuite>,
}

/// One case's test suite.
#[derive(Clone, Debug)]
pub struct TestSuite {
    /// The case's name.
    pub name: String,
    /// Its judged items, in order.
    pub cases: Vec<TestCase>,
}

/// One judged item of a case (a channel, the contact, the impact) or the
/// run of a case that errored.
#[derive(Clone, Debug)]
pub struct TestCase {
    /// `occupant.<case>`.
    pub classname: String,
    /// The item: a channel's name, `contact`, `injury`, `coverage`, `run`.
    pub name: String,
    /// How it ended.
    pub outcome: TestOutcome,
}

/// How a test case ended.
#[derive(Clone, Debug)]
pub enum TestOutcome {
    /// Within every tolerance.
    Passed,
    /// Out of tolerance: every failure message, at least one.
    Failed(Vec<String>),
    /// Did not run to a verdict: the message and the detail under it.
    Errored {
        /// The error and its causes, on one line.
        message: String,
        /// Where it came from (`source: <file>`).
        detail: String,
    },
}

impl TestSuites {
    /// Test cases in all.
    pub fn tests(&self) -> usize {
        self.suites.iter().map(|s| s.cases.len()).sum()
    }

    /// Test cases that failed.
    pub fn failures(&self) -> usize {
        self.suites.iter().map(TestSuite::failures).sum()
    }

    /// Test cases that errored.
    pub fn errors(&self) -> usize {
        self.suites.iter().map(TestSuite::errors).sum()
    }
}

impl TestSuite {
    /// Test cases that failed.
    pub fn failures(&self) -> usize {
        self.cases
            .iter()
            .filter(|c| matches!(c.outcome, TestOutcome::Failed(_)))
            .count()
    }

    /// Test cases that errored.
    pub fn errors(&self) -> usize {
        self.cases
            .iter()
            .filter(|c| matches!(c.outcome, TestOutcome::Errored { .. }))
            .count()
    }
}

impl TestOutcome {
    /// Passed when there is no failure.
    pub fn of_failures(failures: &[String]) -> TestOutcome {
        if failures.is_empty() {
            TestOutcome::Passed
        } else {
            TestOutcome::Failed(failures.to_vec())
        }
    }
}
