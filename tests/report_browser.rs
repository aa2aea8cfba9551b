//! The HTML report in a real headless browser (Chromium): every figure is
//! laid out with a non-empty box. Needs `chromium` on the PATH (or in
//! `$CHROMIUM`); `.ci/run` installs it and runs this test explicitly:
//! `cargo test --locked --test report_browser -- --ignored`.

use assert_cmd::Command;
use std::path::Path;

fn chromium() -> String {
    std::env::var("CHROMIUM").unwrap_or_else(|_| "chromium".to_owned())
}

/// The page's DOM after load, as the browser serialized it.
fn dump_dom(page: &Path, profile: &Path) -> String {
    let out = std::process::Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot start {} (install Debian's chromium): {e}",
                chromium()
            )
        });
    assert!(
        out.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn attribute(dom: &str, name: &str) -> Option<usize> {
    let key = format!("{name}=\"");
    let start = dom.find(&key)? + key.len();
    dom[start..].split('"').next()?.parse().ok()
}

#[test]
#[ignore = "needs Chromium; .ci/run installs it and runs this test"]
fn every_figure_of_the_html_report_renders() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    Command::cargo_bin("occupant")
        .unwrap()
        .args(["check", scenarios.join("paper.toml").to_str().unwrap()])
        .args(["--out", out.to_str().unwrap()])
        .env_remove("GITHUB_STEP_SUMMARY")
        .assert()
        .code(0);
    let page = out.join("report.html");
    let html = std::fs::read_to_string(&page).unwrap();
    // self-contained: nothing fetched (SVG namespaces are names, not fetches)
    for external in ["src=\"http", "href=\"http", "<link ", "@import", "url(http"] {
        assert!(!html.contains(external), "the report refers to {external}");
    }
    let figures_in_file = html.matches("<figure ").count();
    assert_eq!(
        figures_in_file,
        7 + 1 + occupant::history::Channel::ALL.len(),
        "the paper's 7 figures, the poses, a difference per channel"
    );
    let dom = dump_dom(&page, &dir.path().join("profile"));
    let figures = attribute(&dom, "data-figures").expect("the page's load script ran");
    let rendered = attribute(&dom, "data-figures-rendered").expect("the page's load script ran");
    assert_eq!(figures, figures_in_file, "the browser saw every figure");
    assert_eq!(
        rendered, figures,
        "every figure rendered with a non-empty box"
    );
}
