//! The HTML report in a real headless browser (Chromium): every figure is
//! laid out with a non-empty box. Needs `chromium` on the PATH (or in
//! `$CHROMIUM`); `.ci/run` installs it and runs this test explicitly:
//! `cargo test --release --locked --test main report_browser:: -- --ignored`.

use assert_cmd::Command;
use std::path::Path;

fn chromium() -> String {
    std::env::var("CHROMIUM").unwrap_or_else(|_| "chromium".to_owned())
}

/// The page's DOM after load, as the browser serialized it.
fn dump_dom(page: &Path, profile: &Path) -> String {
    dump_dom_at(page, "", profile)
}

/// [`dump_dom`] of the page at `fragment` (`#frame=K` moves every
/// animation's slider to frame K, firing its input event).
fn dump_dom_at(page: &Path, fragment: &str, profile: &Path) -> String {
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
        .arg(format!("file://{}{fragment}", page.display()))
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
        7 + 1 + 1 + occupant::history::Channel::ALL.len(),
        "the paper's 7 figures, the poses, the head acceleration the HIC is computed on, a difference per channel"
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

/// The value of attribute `name` of the first element after `marker`.
fn attribute_after(dom: &str, marker: &str, name: &str) -> String {
    let start = dom
        .find(marker)
        .unwrap_or_else(|| panic!("{marker} in the page"));
    let key = format!("{name}=\"");
    let from = start + dom[start..].find(&key).expect("the attribute") + key.len();
    dom[from..].split('"').next().unwrap().to_owned()
}

/// Moving the animation's slider redraws both solvers' poses and moves the
/// cursor on the case's figures to the same time.
#[test]
#[ignore = "needs Chromium; .ci/run installs it and runs this test"]
fn the_animation_slider_moves_the_pose_and_the_cursor() {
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
    assert!(
        html.contains("<div class=\"animation\""),
        "the animation is in the page"
    );
    assert!(
        html.contains("class=\"time-cursor\""),
        "the figures carry a cursor"
    );
    let at =
        |fragment: &str, profile: &str| dump_dom_at(&page, fragment, &dir.path().join(profile));
    let start = at("", "p0");
    let later = at("#frame=150", "p1");
    assert_eq!(
        attribute_after(&start, "<div class=\"animation\"", "data-frame"),
        "0"
    );
    assert_eq!(
        attribute_after(&later, "<div class=\"animation\"", "data-frame"),
        "150"
    );
    for solver in ["<g class=\"analytic\"", "<g class=\"engine\""] {
        let (a, b) = (
            attribute_after(&start, solver, "points"),
            attribute_after(&later, solver, "points"),
        );
        assert_ne!(a, b, "{solver}: the pose moved with the slider");
        assert_ne!(a, "0,0", "{solver}: drawn at load");
    }
    let cursor = |dom: &str| {
        let x: f64 = attribute_after(dom, "class=\"time-cursor\"", "x1")
            .parse()
            .unwrap();
        let visible = attribute_after(dom, "class=\"time-cursor\"", "visibility");
        (x, visible)
    };
    let (x0, v0) = cursor(&start);
    let (x1, v1) = cursor(&later);
    assert_eq!((v0.as_str(), v1.as_str()), ("visible", "visible"));
    assert!(x1 > x0 + 100.0, "the cursor moved on in time: {x0} -> {x1}");
}

/// A comparison of datasets and channels whose names hold markup: the
/// browser builds no element from them (the page's scripts are its own
/// two, no `<b>` or `<img>` appears) and shows them as text.
#[test]
#[ignore = "needs Chromium; .ci/run installs it and runs this test"]
fn hostile_names_build_no_element_in_the_browser() {
    let dir = tempfile::tempdir().unwrap();
    let hostile =
        "<script>document.title='owned'<b>x<img src=x onerror=alert(1)> \" onload=\"y `c` |";
    let csv = format!(
        "t_s,\"{}\"\n{}",
        hostile.replace('"', "\"\""),
        (0..200)
            .map(|k| format!("{},{}\n", k as f64 / 1e4, (k as f64 * 0.01).sin()))
            .collect::<String>()
    );
    let reference = dir
        .path()
        .join(format!("ref {}.csv", hostile.replace('/', "∕")));
    std::fs::write(&reference, &csv).unwrap();
    let out = dir.path().join("out");
    Command::cargo_bin("occupant")
        .unwrap()
        .arg("compare")
        .args([&reference, &reference])
        .arg("--out")
        .arg(&out)
        .env_remove("GITHUB_STEP_SUMMARY")
        .assert()
        .code(0);
    let page = out.join("report.html");
    let dom = dump_dom(&page, &dir.path().join("profile"));
    assert!(
        dom.contains("<title>occupant compare</title>"),
        "the title is the page's"
    );
    assert_eq!(dom.matches("<script").count(), 2, "only the page's scripts");
    assert!(
        !dom.contains("<b>") && !dom.contains("<img"),
        "no element from a name"
    );
    assert!(
        dom.contains("&lt;script&gt;document.title='owned'&lt;b&gt;x&lt;img"),
        "the names shown as text"
    );
}
