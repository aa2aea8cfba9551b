//! The JUnit renderer of the report model: `junit.xml`, a test suite per
//! case, a test case per judged item; every name and message escaped for
//! XML ([`xml`], [`xml_attr`]).

use super::escape::{xml, xml_attr};
use super::model::{TestOutcome, TestSuites};
use std::fmt::Write as _;

/// The file a check's or a comparison's JUnit report is written to.
pub const FILE: &str = "junit.xml";

/// `tests` as JUnit XML: the counts on every suite and on the whole are
/// the model's, a failure's `message` is its first line and its text
/// every line, an error's text its message and its detail.
pub fn render(tests: &TestSuites) -> String {
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<testsuites name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"{}\">",
        xml_attr(&tests.name),
        tests.tests(),
        tests.failures(),
        tests.errors()
    );
    for suite in &tests.suites {
        let _ = writeln!(
            out,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"{}\">",
            xml_attr(&suite.name),
            suite.cases.len(),
            suite.failures(),
            suite.errors()
        );
        for case in &suite.cases {
            let _ = write!(
                out,
                "    <testcase classname=\"{}\" name=\"{}\"",
                xml_attr(&case.classname),
                xml_attr(&case.name)
            );
            match &case.outcome {
                TestOutcome::Passed => out.push_str("/>\n"),
                TestOutcome::Failed(failures) => {
                    let _ = writeln!(
                        out,
                        ">\n      <failure message=\"{}\" type=\"tolerance\">{}</failure>\n    </testcase>",
                        xml_attr(failures.first().map_or("", String::as_str)),
                        xml(&failures.join("\n"))
                    );
                }
                TestOutcome::Errored { message, detail } => {
                    let _ = writeln!(
                        out,
                        ">\n      <error message=\"{}\" type=\"error\">{}\n{}</error>\n    </testcase>",
                        xml_attr(message),
                        xml(message),
                        xml(detail)
                    );
                }
            }
        }
        out.push_str("  </testsuite>\n");
    }
    out.push_str("</testsuites>\n");
    out
}
