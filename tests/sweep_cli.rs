//! `occupant sweep` and `occupant merge` through the real binary, in
//! temporary directories: rows against single `occupant run`s, the same
//! bytes for any number of threads, shards merged, a sweep killed and
//! resumed, the refusals of bad sweep files and bad merges, and the exit
//! codes (0 all ok, 1 a run failed, 2 invalid input).

use assert_cmd::Command;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tempfile::TempDir;

fn occupant() -> Command {
    Command::cargo_bin("occupant").expect("binary is built")
}

fn repo(path: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A temporary folder with `base.toml` and `sweep.toml`.
fn setup(base: &str, sweep: &str) -> TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("base.toml"), base).unwrap();
    std::fs::write(dir.path().join("sweep.toml"), sweep).unwrap();
    dir
}

fn sweep(dir: &Path, out: &str, args: &[&str]) -> std::process::Output {
    occupant()
        .arg("sweep")
        .arg(dir.join("sweep.toml"))
        .args(["--out", dir.join(out).to_str().unwrap()])
        .args(args)
        .env("CI", "1")
        .output()
        .unwrap()
}

fn text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[track_caller]
fn assert_exit(o: &std::process::Output, code: i32) {
    assert_eq!(o.status.code(), Some(code), "{}", text(o));
}

fn bytes(path: PathBuf) -> Vec<u8> {
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `summary.json` without its timing: what must not depend on how the
/// sweep was run.
fn summary_without_timing(folder: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_slice(&bytes(folder.join("summary.json"))).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    v
}

/// Every file of a folder (recursively), by relative path.
fn files(folder: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![folder.to_owned()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(folder).unwrap().display().to_string();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// Every output of a sweep folder but `summary.json`, which is compared
/// without its timing.
fn outputs_but_summary(folder: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut f = files(folder);
    f.remove("summary.json");
    f
}

fn rows(folder: &Path) -> Vec<BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(folder.join("runs.csv")).unwrap();
    let header = r.headers().unwrap().clone();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            header
                .iter()
                .zip(rec.iter())
                .map(|(h, v)| (h.to_owned(), v.to_owned()))
                .collect()
        })
        .collect()
}

/// The paper impact with three parameters on a Latin hypercube.
const LHS_SWEEP: &str = r#"
name = "lhs"
base = "base.toml"
design = "latin_hypercube"
samples = 48
seed = 11

[[parameter]]
key = "occupant.neck_stiffness_n_m_per_rad"
from = 150.0
to = 300.0
spacing = "log"

[[parameter]]
key = "occupant.head_mass_kg"
from = 4.5
to = 6.0

[[parameter]]
key = "panel.instrument_panel.dx_m"
from = -0.04
to = 0.04
"#;

/// A short paper impact: the head reaches the panel at 61 ms, so 80 ms
/// spans the impact and its HIC.
fn impact_base() -> String {
    repo("scenarios/paper_impact.toml").replace("t_end_s = 0.1", "t_end_s = 0.08")
}

/// The report's figures are drawn in parallel on the sweep's threads: on a
/// grid (scatter plots and heat maps) the report and every figure are the
/// same bytes, in the same order, drawn on one thread or two.
#[test]
fn val_a_grids_report_and_figures_are_the_same_bytes_on_one_and_two_jobs() {
    let grid = r#"
name = "grid"
base = "base.toml"
design = "grid"

[[parameter]]
key = "occupant.neck_stiffness_n_m_per_rad"
from = 150.0
to = 300.0
steps = 3

[[parameter]]
key = "occupant.head_mass_kg"
from = 4.5
to = 6.0
steps = 3
"#;
    let dir = setup(&impact_base(), grid);
    let one = sweep(dir.path(), "one", &["--jobs", "1"]);
    assert_exit(&one, 0);
    let two = sweep(dir.path(), "two", &["--jobs", "2"]);
    assert_exit(&two, 0);
    let (a, b) = (dir.path().join("one/grid"), dir.path().join("two/grid"));
    let (fa, fb) = (outputs_but_summary(&a), outputs_but_summary(&b));
    let heats = fa.keys().filter(|k| k.contains("figures/heat_")).count();
    let scatters = fa.keys().filter(|k| k.contains("_vs_")).count();
    assert!(
        heats > 10 && scatters > 20,
        "{heats} heat maps, {scatters} scatter plots"
    );
    assert_eq!(fa, fb, "report and figures");
    // the report links every figure drawn
    let html = String::from_utf8(fa["report.html"].clone()).unwrap();
    for k in fa.keys().filter(|k| k.starts_with("figures/")) {
        assert!(html.contains(k.as_str()), "{k} not linked");
    }
}

/// A one-parameter grid's line is marked at each run up to 200 runs
/// (`report::sweep::MAX_MARKED`), and drawn without markers beyond, where
/// they would merge into a band.
#[test]
fn a_one_parameter_grids_line_is_marked_up_to_200_runs() {
    for (steps, marked) in [(200, true), (201, false)] {
        let text = format!(
            "name = \"line\"\nbase = \"base.toml\"\n[[parameter]]\nkey = \"vehicle.speed_m_per_s\"\nfrom = 13.0\nto = 17.0\nsteps = {steps}\n"
        );
        let base = repo("scenarios/paper.toml").replace("t_end_s = 0.1", "t_end_s = 0.01");
        let dir = setup(&base, &text);
        assert_exit(&sweep(dir.path(), "out", &[]), 0);
        let svg = String::from_utf8(bytes(
            dir.path()
                .join("out/line/figures/max_x1_m_vs_vehicle.speed_m_per_s.svg"),
        ))
        .unwrap();
        let circles = svg.matches("<circle").count();
        assert_eq!(circles, if marked { steps } else { 0 }, "{steps} runs");
        assert!(svg.contains("<polyline"), "the line itself, {steps} runs");
    }
}

#[test]
fn regress_runs_csv_is_the_same_bytes_for_one_and_two_jobs() {
    let dir = setup(&impact_base(), LHS_SWEEP);
    let one = sweep(dir.path(), "one", &["--jobs", "1"]);
    assert_exit(&one, 0);
    let two = sweep(dir.path(), "two", &["--jobs", "2"]);
    assert_exit(&two, 0);
    let (a, b) = (dir.path().join("one/lhs"), dir.path().join("two/lhs"));
    assert_eq!(rows(&a).len(), 48, "one row per run");
    assert!(
        bytes(a.join("runs.csv")) == bytes(b.join("runs.csv")),
        "runs.csv differs between --jobs 1 and --jobs 2"
    );
    assert_eq!(
        outputs_but_summary(&a),
        outputs_but_summary(&b),
        "report and figures"
    );
    assert_eq!(summary_without_timing(&a), summary_without_timing(&b));
    let runs: Vec<u64> = rows(&a).iter().map(|r| r["run"].parse().unwrap()).collect();
    assert_eq!(runs, (0..48).collect::<Vec<_>>(), "rows in run order");
}

#[test]
fn regress_shards_merged_are_the_unsharded_sweep_apart_from_timing() {
    let dir = setup(&impact_base(), LHS_SWEEP);
    assert_exit(&sweep(dir.path(), "whole", &[]), 0);
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let o = sweep(
            dir.path(),
            &format!("part{k}"),
            &["--shard", &shard, "--jobs", "1"],
        );
        assert_exit(&o, 0);
        let part = rows(&dir.path().join(format!("part{k}/lhs")));
        assert!(
            part.iter()
                .all(|r| r["run"].parse::<u64>().unwrap() % 3 == k - 1),
            "shard {shard} runs the runs ≡ {} (mod 3)",
            k - 1
        );
    }
    // the parts in any order
    let merged = occupant()
        .arg("merge")
        .args([3, 1, 2].map(|k| dir.path().join(format!("part{k}/lhs"))))
        .args(["--out", dir.path().join("merged").to_str().unwrap()])
        .output()
        .unwrap();
    assert_exit(&merged, 0);
    let (whole, merged) = (dir.path().join("whole/lhs"), dir.path().join("merged/lhs"));
    assert!(
        bytes(whole.join("runs.csv")) == bytes(merged.join("runs.csv")),
        "merged runs.csv differs from the unsharded sweep's"
    );
    assert_eq!(outputs_but_summary(&whole), outputs_but_summary(&merged));
    assert_eq!(
        summary_without_timing(&whole),
        summary_without_timing(&merged)
    );
}

/// The two shards of the grid sweep, under `<prefix>1` and `<prefix>2`.
fn two_shards(dir: &Path, prefix: &str) {
    for k in 1..=2 {
        let shard = format!("{k}/2");
        assert_exit(
            &sweep(dir, &format!("{prefix}{k}"), &["--shard", &shard]),
            0,
        );
    }
}

fn merge(parts: &[PathBuf], out: &Path) -> std::process::Output {
    occupant()
        .arg("merge")
        .args(parts)
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap()
}

const GRID_SWEEP: &str = r#"
name = "grid"
base = "base.toml"

[[parameter]]
key = "vehicle.speed_m_per_s"
values = [12.0, 15.0]

[[parameter]]
key = "occupant.head_mass_kg"
from = 5.0
to = 6.0
steps = 3
"#;

fn short_paper() -> String {
    repo("scenarios/paper.toml").replace("t_end_s = 0.1", "t_end_s = 0.03")
}

#[test]
fn merge_refuses_parts_of_another_sweep_overlapping_or_missing() {
    let dir = setup(&short_paper(), GRID_SWEEP);
    two_shards(dir.path(), "a");
    // the same sweep with another value: another sweep
    std::fs::write(
        dir.path().join("sweep.toml"),
        GRID_SWEEP.replace("[12.0, 15.0]", "[12.0, 14.0]"),
    )
    .unwrap();
    two_shards(dir.path(), "b");
    let part = |name: &str| dir.path().join(name).join("grid");
    let out = dir.path().join("merged");
    let cases: [(&str, Vec<PathBuf>, &[&str]); 3] = [
        (
            "parts of two sweeps",
            vec![part("a1"), part("b2")],
            &["belongs to another sweep"],
        ),
        (
            "a shard twice",
            vec![part("a1"), part("a1"), part("a2")],
            &["1/2 is given twice", "overlap"],
        ),
        (
            "a shard missing",
            vec![part("a1")],
            &["shard 2/2 is missing"],
        ),
    ];
    for (what, parts, words) in cases {
        let o = merge(&parts, &out);
        assert_exit(&o, 2);
        let t = text(&o);
        for w in words {
            assert!(t.contains(w), "{what}: {w:?} not in {t}");
        }
        assert!(
            !out.join("grid/runs.csv").exists(),
            "{what}: nothing merged"
        );
    }
    // a part that lost a row does not cover its runs
    let cut = dir.path().join("cut/grid");
    std::fs::create_dir_all(&cut).unwrap();
    std::fs::copy(part("a2").join("summary.json"), cut.join("summary.json")).unwrap();
    let runs = std::fs::read_to_string(part("a2").join("runs.csv")).unwrap();
    let kept: Vec<&str> = runs.lines().take(3).collect();
    std::fs::write(cut.join("runs.csv"), kept.join("\n") + "\n").unwrap();
    let o = merge(&[part("a1"), cut], &out);
    assert_exit(&o, 2);
    assert!(text(&o).contains("ends before run 5"), "{}", text(&o));
    // the parts themselves merge
    assert_exit(&merge(&[part("a2"), part("a1")], &out), 0);
    assert_eq!(rows(&out.join("grid")).len(), 6);
}

#[test]
fn regress_a_sweep_killed_twice_and_resumed_writes_the_same_bytes() {
    // enough short analytic runs to kill the sweep part-way on one thread
    let base = repo("scenarios/paper.toml").replace("t_end_s = 0.1", "t_end_s = 0.01");
    let sweep_text = r#"
name = "kill"
base = "base.toml"
design = "latin_hypercube"
samples = 3000
seed = 4

[[parameter]]
key = "occupant.neck_stiffness_n_m_per_rad"
from = 100.0
to = 400.0

[[parameter]]
key = "vehicle.speed_m_per_s"
from = 10.0
to = 16.0
"#;
    let dir = setup(&base, sweep_text);
    assert_exit(&sweep(dir.path(), "reference", &["--jobs", "2"]), 0);
    let reference = bytes(dir.path().join("reference/kill/runs.csv"));
    let total_lines = reference.iter().filter(|b| **b == b'\n').count();
    let runs = dir.path().join("killed/kill/runs.csv");
    // kill points drawn at random (the seed printed, to replay a failure)
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos() as u64;
    println!("kill seed {seed}");
    let mut rng = seed | 1;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    for round in 0..2 {
        let mut args = vec![
            "sweep".to_owned(),
            dir.path().join("sweep.toml").display().to_string(),
            "--out".to_owned(),
            dir.path().join("killed").display().to_string(),
            "--jobs".to_owned(),
            "1".to_owned(),
        ];
        if round > 0 {
            args.push("--resume".to_owned());
        }
        let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("occupant"))
            .args(&args)
            .env("CI", "1")
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // kill once a random number of rows more are written (a row count,
        // not a time, so a fast machine cannot finish first)
        let lines = |p: &Path| {
            std::fs::read(p)
                .map(|b| b.iter().filter(|c| **c == b'\n').count())
                .unwrap_or(0)
        };
        let started = std::time::Instant::now();
        let target = lines(&runs) + 1 + (next() % 400) as usize;
        while lines(&runs) < target && started.elapsed().as_secs() < 60 {
            std::thread::sleep(std::time::Duration::from_micros(200));
        }
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let at_kill = lines(&runs);
        assert!(
            at_kill < total_lines,
            "round {round}: the sweep finished before the kill ({at_kill} lines): make it longer"
        );
        println!("round {round}: killed with {at_kill} of {total_lines} lines");
    }
    let o = occupant()
        .args(["sweep", dir.path().join("sweep.toml").to_str().unwrap()])
        .args(["--out", dir.path().join("killed").to_str().unwrap()])
        .args(["--jobs", "2", "--resume"])
        .output()
        .unwrap();
    assert_exit(&o, 0);
    assert!(
        bytes(runs.clone()) == reference,
        "a killed and resumed sweep's runs.csv differs from the uninterrupted one"
    );
    let summary = summary_without_timing(&dir.path().join("killed/kill"));
    assert_eq!(summary["complete"], true);
    assert_eq!(summary["ok"], 3000);
}

#[test]
fn resume_refuses_a_folder_of_another_sweep() {
    let dir = setup(&short_paper(), GRID_SWEEP);
    assert_exit(&sweep(dir.path(), "out", &[]), 0);
    std::fs::write(
        dir.path().join("sweep.toml"),
        GRID_SWEEP.replace("[12.0, 15.0]", "[12.0, 14.0]"),
    )
    .unwrap();
    let o = sweep(dir.path(), "out", &["--resume"]);
    assert_exit(&o, 2);
    assert!(text(&o).contains("another sweep"), "{}", text(&o));
    // a resumed complete sweep runs nothing and keeps its rows
    std::fs::write(dir.path().join("sweep.toml"), GRID_SWEEP).unwrap();
    let before = bytes(dir.path().join("out/grid/runs.csv"));
    assert_exit(&sweep(dir.path(), "out", &[]), 0);
    let o = sweep(dir.path(), "out", &["--resume"]);
    assert_exit(&o, 0);
    assert!(text(&o).contains(" 0 run now"), "{}", text(&o));
    assert!(bytes(dir.path().join("out/grid/runs.csv")) == before);
}

#[test]
fn bad_sweep_files_exit_2_naming_the_file_the_parameter_and_the_rule() {
    let head = "name = \"bad\"\nbase = \"base.toml\"\n";
    let cases: [(&str, String, &[&str]); 8] = [
        (
            "a key that does not exist",
            format!("{head}[[parameter]]\nkey = \"occupant.neck_stifness\"\nvalues = [1.0]\n"),
            &["parameter[0]", "occupant.neck_stifness", "unknown key"],
        ),
        (
            "a value outside the key's rule",
            format!("{head}[[parameter]]\nkey = \"occupant.head_mass_kg\"\nvalues = [5.0, 0.0]\n"),
            &["parameter[0]", "occupant.head_mass_kg", "= 0", "from 0.001"],
        ),
        (
            "values together with from/to",
            format!(
                "{head}[[parameter]]\nkey = \"occupant.head_mass_kg\"\nvalues = [5.0]\nfrom = 4.0\nto = 6.0\n"
            ),
            &[
                "parameter[0]",
                "occupant.head_mass_kg",
                "`values` and `from` together",
            ],
        ),
        (
            "values under latin_hypercube",
            format!(
                "{head}design = \"latin_hypercube\"\nsamples = 10\n[[parameter]]\nkey = \"occupant.head_mass_kg\"\nvalues = [5.0]\n"
            ),
            &[
                "parameter[0]",
                "occupant.head_mass_kg",
                "applies to a grid only",
            ],
        ),
        (
            "an unknown panel",
            format!("{head}[[parameter]]\nkey = \"panel.glovebox.dx_m\"\nvalues = [0.1]\n"),
            &[
                "parameter[0]",
                "panel.glovebox.dx_m",
                "no panel named \"glovebox\"",
                "instrument_panel",
            ],
        ),
        (
            "a combination the scenario refuses (each value alone is valid)",
            format!(
                "{head}[[parameter]]\nkey = \"head.center_from_neck_m\"\nvalues = [0.12, 0.2]\n[[parameter]]\nkey = \"occupant.head_length_m\"\nvalues = [0.24, 0.15]\n"
            ),
            &[
                "run 3",
                "head.center_from_neck_m = 0.2",
                "occupant.head_length_m = 0.15",
                "must lie on body 3",
            ],
        ),
        (
            "a non-numeric key",
            format!("{head}[[parameter]]\nkey = \"simulation.stop_at_contact\"\nvalues = [1.0]\n"),
            &[
                "parameter[0]",
                "simulation.stop_at_contact",
                "a boolean",
                "not a number",
            ],
        ),
        (
            "a grid range without steps",
            format!("{head}[[parameter]]\nkey = \"occupant.head_mass_kg\"\nfrom = 4.0\nto = 6.0\n"),
            &["parameter[0]", "occupant.head_mass_kg", "missing `steps`"],
        ),
    ];
    for (what, sweep_text, words) in cases {
        let dir = setup(&short_paper(), &sweep_text);
        let o = sweep(dir.path(), "out", &[]);
        assert_exit(&o, 2);
        let t = text(&o);
        assert!(
            t.contains("sweep.toml"),
            "{what}: names the sweep file: {t}"
        );
        for w in words {
            assert!(t.contains(w), "{what}: {w:?} not in {t}");
        }
        assert!(
            !dir.path().join("out").exists(),
            "{what}: refused before anything ran or was written"
        );
    }
}

#[test]
fn a_failed_run_is_a_row_the_rest_still_run_and_the_sweep_exits_1() {
    // moved 0.5 m back, the panel overlaps the head at t = 0: refused by the
    // limits checked before a run, which the sweep records and goes on
    let sweep_text = r#"
name = "fails"
base = "base.toml"
[[parameter]]
key = "panel.instrument_panel.dx_m"
values = [0.0, -0.5, 0.02]
"#;
    let dir = setup(&short_paper(), sweep_text);
    let o = sweep(dir.path(), "out", &[]);
    assert_exit(&o, 1);
    let r = rows(&dir.path().join("out/fails"));
    let status: Vec<&str> = r.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status, ["ok", "error", "ok"]);
    assert!(
        r[1]["message"].contains("touches or overlaps"),
        "{:?}",
        r[1]
    );
    assert!(!r[1]["message"].contains('\n'), "one line");
    assert!(r[1]["max_x1_m"].is_empty(), "no figures for a failed run");
    assert!(text(&o).contains("run 1 failed"), "{}", text(&o));
    let s = summary_without_timing(&dir.path().join("out/fails"));
    assert_eq!((s["ok"].as_u64(), s["error"].as_u64()), (Some(2), Some(1)));
}

/// `paper_impact.toml` with the head's mass, the car's speed and the
/// panel's x offset set by hand (independently of the sweep's editing).
fn impact_by_hand(head_mass: f64, speed: f64, dx: f64) -> String {
    let base = impact_base();
    let points = format!(
        "points_m = [[{}, 0.2], [{}, 0.2], [{}, 0.6], [{}, 0.6]]",
        0.55 + dx,
        0.80 + dx,
        0.80 + dx,
        0.55 + dx
    );
    let t = base
        .replace(
            "head_mass_kg = 5.52",
            &format!("head_mass_kg = {head_mass:?}"),
        )
        .replace(
            "speed_m_per_s = 15.0",
            &format!("speed_m_per_s = {speed:?}"),
        )
        .replace(
            "points_m = [[0.55, 0.20], [0.80, 0.20], [0.80, 0.60], [0.55, 0.60]]",
            &points,
        );
    assert_ne!(t, base);
    t
}

/// The figures of a solver's `summary.json` under the sweep's column names.
fn summary_figures(solver: &serde_json::Value) -> Vec<(&'static str, Option<f64>)> {
    let num = |v: &serde_json::Value| v.as_f64();
    let contact = &solver["contact"];
    let injury = &solver["injury"];
    vec![
        ("max_x1_m", num(&solver["max_x1_m"])),
        ("t_v1_zero_s", num(&solver["t_v1_zero_s"])),
        ("theta2_end_rad", num(&solver["theta2_end_rad"])),
        ("theta3_end_rad", num(&solver["theta3_end_rad"])),
        (
            "max_v_cg3_rel_m_per_s",
            num(&solver["max_v_cg3_rel_m_per_s"]),
        ),
        ("contact_t_s", num(&contact["t_s"])),
        (
            "closing_speed_m_per_s",
            num(&contact["closing_speed_m_per_s"]),
        ),
        (
            "head_speed_rel_m_per_s",
            num(&contact["head_speed_rel_m_per_s"]),
        ),
        ("hic15", num(&injury["hic15"])),
        ("hic36", num(&injury["hic36"])),
        ("a3ms_g", num(&injury["a3ms_g"])),
        ("peak_head_g", num(&injury["peak_g"])),
    ]
}

#[track_caller]
fn assert_row_is_run(row: &BTreeMap<String, String>, solver: &serde_json::Value, prefix: &str) {
    for (name, want) in summary_figures(solver) {
        let cell = &row[&format!("{prefix}{name}")];
        let got = (!cell.is_empty()).then(|| cell.parse::<f64>().unwrap());
        assert_eq!(
            got.map(f64::to_bits),
            want.map(f64::to_bits),
            "run {}: {prefix}{name}: sweep {cell:?}, occupant run {want:?}",
            row["run"]
        );
    }
    assert_eq!(
        row[&format!("{prefix}contact_panel")],
        solver["contact"]["panel"].as_str().unwrap_or(""),
    );
}

#[test]
fn val_sampled_rows_equal_single_occupant_runs_exactly() {
    let sweep_text = r#"
name = "rows"
base = "base.toml"
[[parameter]]
key = "occupant.head_mass_kg"
values = [5.0, 6.0]
[[parameter]]
key = "vehicle.speed_m_per_s"
values = [13.0, 15.0]
[[parameter]]
key = "panel.instrument_panel.dx_m"
values = [-0.05, 0.03]
"#;
    let dir = setup(&impact_base(), sweep_text);
    assert_exit(&sweep(dir.path(), "out", &[]), 0);
    let r = rows(&dir.path().join("out/rows"));
    assert_eq!(r.len(), 8);
    // a sample of the rows: the first, the last, one between
    for i in [0usize, 5, 7] {
        let row = &r[i];
        let v = |k: &str| row[k].parse::<f64>().unwrap();
        let scenario = impact_by_hand(
            v("occupant.head_mass_kg"),
            v("vehicle.speed_m_per_s"),
            v("panel.instrument_panel.dx_m"),
        );
        let file = dir.path().join(format!("run{i}.toml"));
        std::fs::write(&file, scenario).unwrap();
        let out = dir.path().join(format!("single{i}"));
        let o = occupant()
            .args(["run", file.to_str().unwrap(), "--solver", "analytic"])
            .args(["--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        assert_exit(&o, 0);
        let s: serde_json::Value =
            serde_json::from_slice(&bytes(out.join("paper_impact/summary.json"))).unwrap();
        assert_row_is_run(row, &s["analytic"], "");
        assert!(!row["hic15"].is_empty(), "the sample reaches the impact");
    }
}

#[test]
fn val_engine_rows_equal_occupant_run_and_pass_is_check_s_verdict() {
    let sweep_text = r#"
name = "both"
base = "base.toml"
solvers = "both"
[[parameter]]
key = "occupant.head_mass_kg"
values = [5.0]
"#;
    let dir = setup(&impact_base(), sweep_text);
    assert_exit(&sweep(dir.path(), "out", &[]), 0);
    let r = rows(&dir.path().join("out/both"));
    let file = dir.path().join("run0.toml");
    std::fs::write(&file, impact_by_hand(5.0, 15.0, 0.0)).unwrap();
    let out = dir.path().join("single");
    let o = occupant()
        .args([
            "check",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .env_remove("GITHUB_STEP_SUMMARY")
        .output()
        .unwrap();
    let check: serde_json::Value =
        serde_json::from_slice(&bytes(out.join("summary.json"))).unwrap();
    let run: serde_json::Value =
        serde_json::from_slice(&bytes(out.join("paper_impact/summary.json"))).unwrap();
    assert_row_is_run(&r[0], &run["analytic"], "");
    assert_row_is_run(&r[0], &run["engine"], "engine_");
    let pass = check["cases"][0]["pass"].as_bool().unwrap();
    assert_eq!(r[0]["pass"], pass.to_string(), "{}", text(&o));
}

#[test]
fn the_example_sweep_loads_and_check_does_not_take_it_for_a_scenario() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let example = root.join("scenarios/sweeps/neck_vs_head.toml");
    let s = occupant::sweep::Sweep::load(&example).expect("the example is valid");
    assert_eq!(s.len(), 45, "3 × 3 × 5 runs");
    s.validate(occupant::sweep::Shard::WHOLE)
        .expect("every run of the example is valid");
    let files = occupant::commands::check::scenario_files(&[root.join("scenarios")]).unwrap();
    assert!(!files.is_empty());
    assert!(
        files
            .iter()
            .all(|f| !f.starts_with(root.join("scenarios/sweeps"))),
        "check reads only the *.toml directly in scenarios/: {files:?}"
    );
}

#[test]
fn a_shard_beyond_its_count_is_refused_by_the_command_line() {
    for bad in ["0/3", "4/3", "1", "a/b"] {
        let o = occupant()
            .args(["sweep", "x.toml", "--shard", bad])
            .output()
            .unwrap();
        assert_exit(&o, 2);
        assert!(text(&o).contains("K/N"), "{bad}: {}", text(&o));
    }
}
