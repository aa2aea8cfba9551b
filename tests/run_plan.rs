//! Issue 20, "no run may lie": one run plan for every command, pulses,
//! energy, long runs and errors, through the library and the real binary,
//! in temporary directories.

use crate::common;

use assert_cmd::Command;
use std::path::Path;

fn occupant() -> Command {
    Command::cargo_bin("occupant").expect("binary is built")
}

fn repo(path: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn out_text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[track_caller]
fn assert_exit(o: &std::process::Output, code: i32) {
    assert_eq!(o.status.code(), Some(code), "{}", out_text(o));
}

fn json(path: &Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_slice(&bytes).unwrap()
}

/// `text` with the line starting `key =` (the first one after `[table]`)
/// replaced by `line`.
fn with_line(text: &str, table: &str, key: &str, line: &str) -> String {
    let start = text
        .find(&format!("[{table}]\n"))
        .unwrap_or_else(|| panic!("the scenario has a [{table}] table"));
    let mut done = false;
    let mut out = text[..start].to_owned();
    for l in text[start..].split_inclusive('\n') {
        if !done && l.trim_start().starts_with(&format!("{key} =")) {
            out.push_str(line);
            out.push('\n');
            done = true;
        } else {
            out.push_str(l);
        }
    }
    assert!(done, "[{table}] has a `{key}` line");
    out
}

fn run(dir: &Path, file: &Path, args: &[&str]) -> std::process::Output {
    occupant()
        .arg("run")
        .arg(file)
        .args(["--out", dir.join("run").to_str().unwrap()])
        .args(args)
        .output()
        .unwrap()
}

fn check(dir: &Path, file: &Path) -> std::process::Output {
    occupant()
        .arg("check")
        .arg(file)
        .args(["--out", dir.join("check").to_str().unwrap()])
        .env_remove("GITHUB_STEP_SUMMARY")
        .output()
        .unwrap()
}

/// A one-run sweep of `base` (its head mass set to the base's own value).
fn sweep_once(dir: &Path, base: &str, solvers: &str) -> std::process::Output {
    std::fs::write(dir.join("base.toml"), base).unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        format!(
            "name = \"once\"\nbase = \"base.toml\"\nsolvers = \"{solvers}\"\n[[parameter]]\nkey = \"occupant.head_mass_kg\"\nvalues = [5.52]\n"
        ),
    )
    .unwrap();
    occupant()
        .arg("sweep")
        .arg(dir.join("sweep.toml"))
        .args(["--out", dir.join("sweep").to_str().unwrap()])
        .env("CI", "1")
        .output()
        .unwrap()
}

fn rows(folder: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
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

// ---------------------------------------------------------------- one plan

/// Pins: `check` and `sweep` replaced a scenario's `[analytic] dt_s` by
/// DOP853, so a step at which RK4 creates energy (`run` exits 2) passed
/// `check` with exit 0 and gave ok sweep rows.
#[test]
fn regress_check_keeps_analytic_dt_s() {
    let dir = tempfile::tempdir().unwrap();
    let text = with_line(
        &repo("scenarios/paper.toml"),
        "analytic",
        "dt_s",
        "dt_s = 0.01",
    );
    let text = with_line(
        &text,
        "simulation",
        "output_interval_s",
        "output_interval_s = 0.01",
    );
    let file = dir.path().join("dt.toml");
    std::fs::write(&file, &text).unwrap();
    let needle = "try a smaller `analytic.dt_s`";

    let o = run(dir.path(), &file, &["--solver", "analytic"]);
    assert_exit(&o, 2);
    assert!(out_text(&o).contains(needle), "{}", out_text(&o));

    let o = check(dir.path(), &file);
    assert_exit(&o, 2);
    assert!(
        out_text(&o).contains(needle),
        "check judges RK4 at 0.01 s: {}",
        out_text(&o)
    );

    // a sweep's failed run is an error row (exit 1 by the sweep's contract:
    // 2 is for invalid input), with the same error as `occupant run`
    let o = sweep_once(dir.path(), &text, "analytic");
    assert_exit(&o, 1);
    let r = rows(&dir.path().join("sweep/once"));
    assert_eq!(r[0]["status"], "error");
    assert!(r[0]["message"].contains(needle), "{:?}", r[0]);
    let plan = &json(&dir.path().join("sweep/once/summary.json"))["plan"]["analytic"];
    assert_eq!(plan["method"], "rk4");
    assert_eq!(plan["dt_s"], 0.01);
}

/// Pins: a sweep ran DOP853 where `occupant run` ran the scenario's RK4,
/// so its HIC15 (6591.399176604809) was not `run`'s (6591.39919845846),
/// though the README says the rows equal `run` to the bit. Both solvers,
/// and the plans recorded in both summaries are the same.
#[test]
fn regress_sweep_row_equals_run_to_the_bit() {
    let dir = tempfile::tempdir().unwrap();
    let base = repo("scenarios/paper_impact.toml");
    let o = sweep_once(dir.path(), &base, "both");
    assert_exit(&o, 0);
    let row = &rows(&dir.path().join("sweep/once"))[0];
    let file = dir.path().join("base.toml");
    let o = run(dir.path(), &file, &[]);
    assert_exit(&o, 0);
    let s = json(&dir.path().join("run/paper_impact/summary.json"));
    for (prefix, solver) in [("", "analytic"), ("engine_", "engine")] {
        for (column, value) in [
            ("hic15", &s[solver]["injury"]["hic15"]),
            ("max_x1_m", &s[solver]["max_x1_m"]),
            ("theta3_end_rad", &s[solver]["theta3_end_rad"]),
        ] {
            let cell: f64 = row[&format!("{prefix}{column}")].parse().unwrap();
            assert_eq!(
                cell.to_bits(),
                value.as_f64().unwrap().to_bits(),
                "{prefix}{column}: sweep {cell}, run {value}"
            );
        }
    }
    let sweep_plan = &json(&dir.path().join("sweep/once/summary.json"))["plan"];
    assert_eq!(sweep_plan, &s["plan"], "one plan for run and sweep");
    assert_eq!(s["plan"]["analytic"]["method"], "rk4");
    assert_eq!(s["plan"]["analytic"]["dt_s"], 1e-4);
}

// ------------------------------------------------------------------ pulses

/// `scenarios/pulse_table.toml` reading `pulses/p.csv` (written by the
/// caller) in `dir`, with `cfc` set as given.
fn table_scenario(dir: &Path, cfc: &str) -> std::path::PathBuf {
    std::fs::create_dir_all(dir.join("pulses")).unwrap();
    let text = repo("scenarios/pulse_table.toml")
        .replace("pulses/barrier_like.csv", "pulses/p.csv")
        .replace("cfc = 60", &format!("cfc = {cfc}"));
    let file = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    file
}

/// A half-sine pulse of 250 m/s² over 0.1 s with a 50 m/s², 100 Hz ripple,
/// sampled at `rate_hz` from −10 ms to 120 ms.
fn rippled_pulse(rate_hz: f64) -> String {
    let mut s = String::from("t_s,a1_m_per_s2\n");
    let n0 = -(0.01 * rate_hz).round() as i64;
    let n1 = (0.12 * rate_hz).round() as i64;
    for i in n0..=n1 {
        let t = i as f64 / rate_hz;
        let a = if (0.0..=0.1).contains(&t) {
            -250.0 * (std::f64::consts::PI * t / 0.1).sin()
                - 50.0 * (std::f64::consts::TAU * 100.0 * t).sin()
        } else {
            0.0
        };
        s.push_str(&format!("{t},{a:.9}\n"));
    }
    s
}

/// Pins: a pulse table's `cfc` was applied at any sampling: a 1 kHz table
/// with `cfc = 1000` ran (exit 0) with its 100 Hz component cut by 40 %,
/// and at 3 kHz the unstable filter's output was blamed on "row 2". The
/// rule is `occupant filter`'s, word for word.
#[test]
fn regress_pulse_cfc_sampling_rate() {
    for rate in [1000.0, 3000.0] {
        let dir = tempfile::tempdir().unwrap();
        let file = table_scenario(dir.path(), "1000");
        std::fs::write(dir.path().join("pulses/p.csv"), rippled_pulse(rate)).unwrap();
        let o = run(dir.path(), &file, &["--solver", "analytic"]);
        assert_exit(&o, 2);
        let err = out_text(&o);
        let rule = format!(
            "sampled at {rate:.0} Hz, too slow for CFC 1000: the filter needs more than 4155 Hz"
        );
        for needle in ["s.toml", "`pulse.cfc` = 1000", "p.csv", rule.as_str()] {
            assert!(err.contains(needle), "{rate} Hz: names {needle:?}: {err}");
        }
        assert!(!err.contains("row 2"), "{err}");
        assert!(
            !dir.path().join("run").join("pulse_table").exists(),
            "nothing written"
        );
        let f = occupant()
            .arg("filter")
            .arg(dir.path().join("pulses/p.csv"))
            .args(["--cfc", "1000", "--channel", "a1_m_per_s2", "--output"])
            .arg(dir.path().join("f.csv"))
            .output()
            .unwrap();
        assert_exit(&f, 2);
        assert!(
            out_text(&f).contains(&rule),
            "the same rule: {}",
            out_text(&f)
        );
    }
    // at 10 kHz the class is carried, and the pulse keeps its ripple: the
    // filter passes 100 Hz nearly whole (J211's CFC 1000 band is flat to
    // 1 kHz), so min a1 is the rippled half-sine's
    let dir = tempfile::tempdir().unwrap();
    let file = table_scenario(dir.path(), "1000");
    std::fs::write(dir.path().join("pulses/p.csv"), rippled_pulse(10_000.0)).unwrap();
    let o = run(dir.path(), &file, &["--solver", "analytic"]);
    assert_exit(&o, 0);
}

/// Pins: "`pulse.file` = "pulses/p.csv": /…/p.csv: /…/p.csv: row 2, …":
/// the table's path was written by the reader and again by the scenario.
#[test]
fn regress_error_chain_names_path_once() {
    let dir = tempfile::tempdir().unwrap();
    let file = table_scenario(dir.path(), "60");
    std::fs::write(
        dir.path().join("pulses/p.csv"),
        "t_s,a1_m_per_s2\n0.0,abc\n0.001,0\n",
    )
    .unwrap();
    let o = run(dir.path(), &file, &["--solver", "analytic"]);
    assert_exit(&o, 2);
    let err = out_text(&o);
    assert!(err.contains("row 2"), "{err}");
    assert!(err.contains("\"abc\""), "{err}");
    // once in the key's value, once as the path read
    assert_eq!(err.matches("p.csv").count(), 2, "{err}");
}

// ------------------------------------------------------------------- check

/// Pins: `check` on a folder with two misspelt scenarios named only the
/// first; every bad file is named, with its key, and nothing is written.
#[test]
fn regress_check_names_all_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    let cases = dir.path().join("cases");
    std::fs::create_dir(&cases).unwrap();
    let paper = repo("scenarios/paper.toml");
    std::fs::write(
        cases.join("a.toml"),
        paper.replace("t_end_s =", "t_ned_s ="),
    )
    .unwrap();
    std::fs::write(
        cases.join("b.toml"),
        paper.replace("name = \"paper\"", "name = \"b\""),
    )
    .unwrap();
    std::fs::write(
        cases.join("c.toml"),
        paper
            .replace("name = \"paper\"", "name = \"c\"")
            .replace("head_mass_kg =", "head_mas_kg ="),
    )
    .unwrap();
    let o = occupant()
        .arg("check")
        .arg(&cases)
        .args(["--out", dir.path().join("check").to_str().unwrap()])
        .env_remove("GITHUB_STEP_SUMMARY")
        .output()
        .unwrap();
    assert_exit(&o, 2);
    let err = String::from_utf8_lossy(&o.stderr);
    for needle in [
        "a.toml",
        "t_ned_s",
        "c.toml",
        "head_mas_kg",
        "2 inputs cannot be used",
    ] {
        assert!(err.contains(needle), "names {needle:?}: {err}");
    }
    assert!(
        !err.contains("b.toml"),
        "the good file is not blamed: {err}"
    );
    assert!(!dir.path().join("check").exists(), "nothing written");
}

/// Pins: `pulse_table.toml` said "ΔV about 16 m/s" with a speed of 16 m/s
/// while its table takes 13.882 m/s off the car, and no run said so. A
/// gap of more than 2 % of the initial speed is warned about on stderr and
/// in `summary.json`; the repository's example now agrees with its table.
#[test]
fn regress_delta_v_warning() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("pulses")).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pulses/barrier_like.csv"),
        dir.path().join("pulses/barrier_like.csv"),
    )
    .unwrap();
    let example = repo("scenarios/pulse_table.toml");
    let file = dir.path().join("s.toml");
    for (speed, warned) in [(16.0, true), (13.5, true), (14.1, false), (13.882, false)] {
        let text = with_line(
            &example,
            "vehicle",
            "speed_m_per_s",
            &format!("speed_m_per_s = {speed:?}"),
        );
        std::fs::write(&file, text).unwrap();
        let o = run(dir.path(), &file, &["--solver", "analytic"]);
        assert_exit(&o, 0);
        let err = String::from_utf8_lossy(&o.stderr);
        let s = json(&dir.path().join("run/pulse_table/summary.json"));
        let dv = s["pulse"]["delta_v_m_per_s"].as_f64().unwrap();
        common::assert_close(dv, 13.882, 5e-4, "the table's ΔV");
        let warnings = s["warnings"].as_array().unwrap();
        assert_eq!(!warnings.is_empty(), warned, "{speed} m/s: {warnings:?}");
        assert_eq!(
            err.contains("warning: the pulse's ΔV is 13.882 m/s"),
            warned,
            "{speed}: {err}"
        );
        if warned {
            assert!(warnings[0].as_str().unwrap().contains("speed_m_per_s"));
        }
    }
    // the repository's example agrees with its table
    let o = run(
        dir.path(),
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pulse_table.toml"),
        &["--solver", "analytic"],
    );
    assert_exit(&o, 0);
    assert!(
        !String::from_utf8_lossy(&o.stderr).contains("warning"),
        "{}",
        out_text(&o)
    );
}

// ------------------------------------------------------ energy, long runs

/// The paper's scenario run on to `t_end` s, written every `interval` s,
/// with the `[engine]` body given.
fn paper_long(dir: &Path, t_end: f64, interval: f64, engine: &str) -> std::path::PathBuf {
    let text = with_line(
        &repo("scenarios/paper.toml"),
        "simulation",
        "t_end_s",
        &format!("t_end_s = {t_end:?}"),
    );
    let text = with_line(
        &text,
        "simulation",
        "output_interval_s",
        &format!("output_interval_s = {interval:e}"),
    );
    let text = common::with_engine(&text, engine);
    let file = dir.join("long.toml");
    std::fs::write(&file, text).unwrap();
    file
}

/// The engine's history rows (`engine.csv` lines after the header).
fn csv_rows(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .skip(1)
        .map(str::to_owned)
        .collect()
}

/// A column of those rows, by the header's name.
fn csv_column(path: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

/// Pins: the paper's scenario run to 2 s stopped in the engine with "the
/// energy rose by 1.2147e2 J … more than the 1.214e2 J" and the advice to
/// lower `engine.dt_s`, which can never help: the double pendulum parts
/// the Richardson pair (runs at dt and dt/2) after about 1.2 s, and their
/// combination is no motion (it creates energy). Now the engine stops
/// extrapolating where the pair has parted (more than
/// `RICHARDSON_SPREAD_RAD` in θ2 or θ3) and goes on with its run at dt/2
/// alone: the run passes at the defaults with both solvers, says when
/// (`engine.richardson_until_s`, a warning on stderr and in `warnings`),
/// and from then on its rows are exactly those of that run alone
/// (`engine.dt_s` = dt/2, `richardson = false`), whose energy stays within
/// one run's bound at that step; before, nothing changed.
#[test]
fn regress_paper_2s_engine_richardson() {
    let dir = tempfile::tempdir().unwrap();
    let defaults = "dt_s = 1e-4\nsubsteps = 4\nrichardson = true";
    let file = paper_long(dir.path(), 2.0, 1e-3, defaults);
    let o = run(dir.path(), &file, &[]);
    assert_exit(&o, 0);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        err.contains("warning: the engine's Richardson extrapolation stopped at t = "),
        "{err}"
    );
    let summary = json(&dir.path().join("run/paper/summary.json"));
    let until = summary["engine"]["richardson_until_s"]
        .as_f64()
        .expect("richardson_until_s is a time");
    assert!((1.0..=1.4).contains(&until), "stopped at {until} s");
    let warnings = summary["warnings"].as_array().unwrap();
    assert!(
        warnings.iter().any(|w| w
            .as_str()
            .unwrap()
            .contains(&format!("stopped at t = {until} s"))),
        "{warnings:?}"
    );
    assert!(
        !err.contains("smaller `engine.dt_s`"),
        "no advice that cannot help: {err}"
    );
    let engine_csv = dir.path().join("run/paper/engine.csv");
    let times = csv_column(&engine_csv, "t_s");
    let k = times
        .iter()
        .position(|t| *t == until)
        .expect("a row at the stop");

    // From the stop on, the engine's history is its run at dt/2 alone (the
    // state there too: the history continues that run's motion).
    let alone_dir = dir.path().join("alone");
    std::fs::create_dir(&alone_dir).unwrap();
    let alone = paper_long(
        &alone_dir,
        2.0,
        1e-3,
        "dt_s = 5e-5\nsubsteps = 4\nrichardson = false",
    );
    let o = run(&alone_dir, &alone, &["--solver", "engine"]);
    assert_exit(&o, 0);
    let alone_csv = alone_dir.join("run/paper/engine.csv");
    let (rows, alone_rows) = (csv_rows(&engine_csv), csv_rows(&alone_csv));
    assert_eq!(rows.len(), alone_rows.len());
    assert_eq!(
        rows[k..],
        alone_rows[k..],
        "the fine run's rows from {until} s"
    );
    assert_ne!(rows[k - 1], alone_rows[k - 1], "extrapolated before");

    // That run's energy within one run's bound at its step, from t = 0:
    // no rise above its lowest by more than 10 s⁻¹·(dt/2)·S, no fall below
    // its highest by more than that plus its springs' allowance per second.
    let scenario =
        occupant::Scenario::parse(&std::fs::read_to_string(&file).unwrap(), &file).unwrap();
    let model = occupant::model::Model::from_scenario(&scenario);
    let scale = model.energy_scale_j(&model.initial);
    let fine_dt = 0.5 * scenario.engine.dt_s;
    let bound = occupant::solver::guard::ENGINE_ENERGY_RISE_REL_PER_S * fine_dt * scale;
    let rate = occupant::solver::guard::engine_loss_rate_j_per_s(
        occupant::solver::limits::highest_spring_frequency(&model).0,
        fine_dt / f64::from(scenario.engine.substeps),
        scale,
    );
    let energy = csv_column(&alone_csv, "energy_j");
    let (mut low, mut high) = (energy[0], energy[0]);
    for (t, e) in times.iter().zip(&energy) {
        assert!(e - low <= bound, "rise {} J at {t} s", e - low);
        assert!(high - e <= bound + rate * t, "loss {} J at {t} s", high - e);
        (low, high) = (low.min(*e), high.max(*e));
    }
    let change = energy.last().unwrap() - energy[0];
    assert!(change < 0.0 && -change < bound + rate * 2.0, "{change} J");

    // Before the stop nothing changed: the rows up to 1 s are those of the
    // same scenario run to 1 s (the pair never parts there; the last row's
    // accelerations are one-sided at a run's end).
    let short_dir = dir.path().join("short");
    std::fs::create_dir(&short_dir).unwrap();
    let short = paper_long(&short_dir, 1.0, 1e-3, defaults);
    let o = run(&short_dir, &short, &["--solver", "engine"]);
    assert_exit(&o, 0);
    let summary = json(&short_dir.join("run/paper/summary.json"));
    assert!(summary["engine"]["richardson_until_s"].is_null());
    assert!(summary["warnings"].as_array().unwrap().is_empty());
    let short_rows = csv_rows(&short_dir.join("run/paper/engine.csv"));
    let n = short_rows.len() - 1;
    assert_eq!(short_rows[..n], rows[..n]);
}

/// Pins the other half of going on with the fine run: that run must be a
/// run the limits would accept alone over the rest of the run. The paper's
/// scenario run on to 5 s at the defaults is accepted before the run (the
/// Richardson pair represents the neck spring over 5 s), but its run at
/// dt/2 alone, from where the pair parts, would lose more than 10 % of the
/// neck mode's energy: refused there, with a step that works wherever the
/// pair parts, and a shorter run that works too.
#[test]
fn regress_paper_2s_engine_richardson_fine_run_springs() {
    let dir = tempfile::tempdir().unwrap();
    let defaults = "dt_s = 1e-4\nsubsteps = 4\nrichardson = true";
    let file = paper_long(dir.path(), 5.0, 1e-3, defaults);
    let o = run(dir.path(), &file, &["--solver", "engine"]);
    assert_exit(&o, 2);
    let err = out_text(&o);
    for needle in [
        "the runs of the Richardson pair",
        "would go on with the run at dt/2 alone",
        "occupant.neck_stiffness_n_m_per_rad",
        "more than the 10 % one run may",
        "lower `engine.dt_s` to",
        "(`simulation.t_end_s`)",
    ] {
        assert!(err.contains(needle), "names {needle:?}: {err}");
    }
    assert!(!dir.path().join("run/paper").exists(), "nothing written");
    let after = |needle: &str| -> f64 {
        let rest = &err[err.find(needle).unwrap() + needle.len()..];
        let end = rest.find(' ').unwrap();
        rest[..end].parse().unwrap()
    };
    // the advised step runs the 5 s
    let step = after("lower `engine.dt_s` to ");
    let file = paper_long(
        dir.path(),
        5.0,
        1e-3,
        &format!("dt_s = {:e}\nsubsteps = 4\nrichardson = true", 0.99 * step),
    );
    assert_exit(&run(dir.path(), &file, &["--solver", "engine"]), 0);
    // and so does the run ended where advised
    let t_end = after("or end the run by t = ");
    let file = paper_long(
        dir.path(),
        (0.99 * t_end * 1e3).floor() / 1e3,
        1e-3,
        defaults,
    );
    assert_exit(&run(dir.path(), &file, &["--solver", "engine"]), 0);
}

/// Pins: `front_stiffness_n_per_m = 1e12` with `--solver engine` ran with
/// exit 0, the energy falling by 96 % (121 430 J to 4 598 J) in a model
/// without dampers, and max x1 1.69e-4 m where the answer is 4.83e-4 m.
/// Now a spring the engine's step cannot represent is refused before the
/// run, the step it needs named; at that step the engine agrees.
#[test]
fn regress_engine_energy_loss_judged() {
    let dir = tempfile::tempdir().unwrap();
    let stiff = with_line(
        &repo("scenarios/paper.toml"),
        "vehicle",
        "front_stiffness_n_per_m",
        "front_stiffness_n_per_m = 1e12",
    );
    let file = dir.path().join("stiff.toml");
    std::fs::write(&file, &stiff).unwrap();
    let o = run(dir.path(), &file, &["--solver", "engine"]);
    assert_exit(&o, 2);
    let err = out_text(&o);
    for needle in [
        "`engine.dt_s` = 0.0001",
        "vehicle.front_stiffness_n_per_m over vehicle.mass_kg",
        "ω²·h·t is 2.407e3",
        "would lose 100.0 % of that mode's energy",
        "lower `engine.dt_s` to",
    ] {
        assert!(err.contains(needle), "names {needle:?}: {err}");
    }
    assert!(!dir.path().join("run/paper").exists(), "nothing written");
    // 5 ms at 4e-7 s with Richardson (ω²·h·t = 0.48, a 5 % loss): accepted, and the engine's max x1 is
    // the closed form's: the car on its spring, v0/ω with ω² = k/m_eff, the
    // mass the spring sees while the hinged torso and head turn freely: the
    // Schur complement of A(0)'s angle block, M − bᵀ·R⁻¹·b (1038.5 kg)
    let short = with_line(&stiff, "simulation", "t_end_s", "t_end_s = 0.005");
    let short = with_line(
        &short,
        "simulation",
        "output_interval_s",
        "output_interval_s = 2e-5",
    );
    let short = with_line(&short, "analytic", "dt_s", "dt_s = 1e-6");
    let short = common::with_engine(&short, "dt_s = 4e-7\nsubsteps = 4\nrichardson = true");
    std::fs::write(&file, short).unwrap();
    let o = run(dir.path(), &file, &[]);
    assert_exit(&o, 0);
    let s = json(&dir.path().join("run/paper/summary.json"));
    let (m1, m2, m3, l2, l3): (f64, f64, f64, f64, f64) = (1026.68, 46.06, 5.52, 0.427, 0.240);
    let (b2, b3) = (m2 * l2 / 2.0 + m3 * l2, m3 * l3 / 2.0);
    let (i2, i3, c) = (
        m2 * l2 * l2 / 3.0 + m3 * l2 * l2,
        m3 * l3 * l3 / 3.0,
        m3 * l2 * l3 / 2.0,
    );
    let det = i2 * i3 - c * c;
    let m_eff = m1 + m2 + m3 - (b2 * (i3 * b2 - c * b3) + b3 * (i2 * b3 - c * b2)) / det;
    let closed = 15.0 / (1e12 / m_eff).sqrt();
    for solver in ["analytic", "engine"] {
        let x = s[solver]["max_x1_m"].as_f64().unwrap();
        common::assert_close(
            x,
            closed,
            1e-3 * closed,
            &format!("{solver} max x1 against v0/ω"),
        );
    }
}

/// Pins: `t_end_s = 4` could not run with both solvers: the ISO/TS 18571
/// rating refused the span ("compare a shorter span", no key named) and
/// the case errored (exit 2), as did sweep rows with both solvers. The
/// first 3 s are rated, the verdict says so, every other judgement covers
/// the whole run. (The rating of 3 s at 10 kHz takes a while.)
#[test]
fn regress_long_run_rated() {
    let dir = tempfile::tempdir().unwrap();
    let file = paper_long(
        dir.path(),
        3.05,
        1e-3,
        "dt_s = 4e-5\nsubsteps = 4\nrichardson = false",
    );
    let o = check(dir.path(), &file);
    // judged, not errored: the chaotic run's engine is far from the
    // analytic solver after 1.2 s, so it fails its tolerances (exit 1)
    assert_exit(&o, 1);
    let s = json(&dir.path().join("check/summary.json"));
    let case = &s["cases"][0];
    assert_eq!(case["status"], "fail", "{case}");
    assert_eq!(
        case["iso18571_rated_s"],
        serde_json::json!([0.0, 3.0]),
        "{case}"
    );
    let rated = case["channels"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["iso18571"].is_object())
        .count();
    assert!(rated >= 10, "the channels are rated: {case}");
    let md = std::fs::read_to_string(dir.path().join("check/report.md")).unwrap();
    assert!(
        md.contains("the ISO/TS 18571 ratings cover 0 s to 3 s of the run's 3.05 s"),
        "{md}"
    );
}

// --------------------------------------------------------------------- HIC

/// Pins: under a contact law the HIC depended on the output interval when
/// it did not divide 1e-4 s: 2.5e-4, 1.3e-4 and 7e-5 s gave HIC15
/// 6590.476, 6590.857 and 6591.136 against 6591.3992, the solvers sampling
/// off the 10 kHz grid and the head channels interpolated onto it. The
/// solvers now sample every point of that grid whatever the output interval
/// (5e-5 s, 1e-5 s, 1e-5 s here), so the figures differ only by the
/// integrators' own errors (RK4 at its step against finer steps: 3e-12 of
/// the HIC; the engine's first-order error, 3e-7).
#[test]
fn regress_hic_independent_of_output_interval() {
    const ANALYTIC_REL: f64 = 1e-8;
    const ENGINE_REL: f64 = 1e-6;
    let dir = tempfile::tempdir().unwrap();
    let base = repo("scenarios/paper_impact.toml");
    let hic = |interval: &str| {
        let text = with_line(
            &base,
            "simulation",
            "output_interval_s",
            &format!("output_interval_s = {interval}"),
        );
        let file = dir.path().join("hic.toml");
        std::fs::write(&file, text).unwrap();
        let o = run(dir.path(), &file, &[]);
        assert_exit(&o, 0);
        let s = json(&dir.path().join("run/paper_impact/summary.json"));
        let figure = |solver: &str| s[solver]["injury"]["hic15"].as_f64().unwrap();
        (
            figure("analytic"),
            figure("engine"),
            s["plan"]["sample_interval_s"].as_f64().unwrap(),
        )
    };
    let (a0, e0, _) = hic("1e-4");
    common::assert_close(a0, 6591.3992, 1e-4, "the reference HIC15 at 1e-4 s");
    for (interval, sampled) in [
        ("2.5e-4", 5e-5),
        ("1.3e-4", 1e-5),
        ("7e-5", 1e-5),
        ("1e-3", 1e-4),
    ] {
        let (a, e, dt) = hic(interval);
        common::assert_close(
            dt,
            sampled,
            1e-15,
            &format!("{interval}: the solvers' sampling"),
        );
        common::assert_close(
            a,
            a0,
            ANALYTIC_REL * a0,
            &format!("analytic HIC15 at {interval} s"),
        );
        common::assert_close(
            e,
            e0,
            ENGINE_REL * e0,
            &format!("engine HIC15 at {interval} s"),
        );
    }
    // an interval that shares no grid with 10 kHz is refused, not guessed
    let text = with_line(
        &base,
        "simulation",
        "output_interval_s",
        "output_interval_s = 1.23456789e-4",
    );
    let file = dir.path().join("odd.toml");
    std::fs::write(&file, text).unwrap();
    let o = run(dir.path(), &file, &[]);
    assert_exit(&o, 2);
    assert!(
        out_text(&o).contains("`simulation.output_interval_s` = 0.000123456789"),
        "{}",
        out_text(&o)
    );
}

// ------------------------------------------------------- a pulse's jumps

/// The paper's occupant driven by `shape`, no panel, through the library
/// with the guard and limits of a run: the analytic histories.
fn pulse_angles(
    shape: occupant::scenario::PulseShape,
    method: occupant::scenario::AnalyticMethod,
) -> Result<Vec<occupant::history::Sample>, String> {
    let mut s = occupant::Scenario::built_in();
    s.vehicle.motion = occupant::scenario::VehicleMotion::Pulse(shape);
    s.head = None;
    s.panels.clear();
    s.analytic.method = method;
    occupant::simulate::simulate(
        &s,
        occupant::solver::Solvers::Analytic,
        None,
        occupant::simulate::Keep::Histories,
    )
    .map(|sim| sim.histories[0].clone())
    .map_err(|e| e.to_string())
}

/// Pins: RK4 refused every pulse with a step at every step size (a
/// trapezoid with `rise_s = 0`, a table whose last value is not 0): the
/// step from the jump took its first stage on the side the jump left, a
/// first-order error (1.22 J at 1e-4 s, 0.122 J at 1e-5 s) the guard
/// blamed on "a passive occupant". Each side of a jump is now its own
/// piece, and RK4 at its default step agrees with DOP853.
#[test]
fn val_rk4_pulse_with_jump_matches_dop853() {
    use occupant::history::Channel;
    use occupant::scenario::{AnalyticMethod, PulseShape};
    const ANGLE_TOL_RAD: f64 = 1e-7;
    let step = PulseShape::Trapezoid {
        peak_m_per_s2: 20.0 * 9.80665,
        rise_s: 0.0,
        plateau_s: 0.04567,
        fall_s: 0.0,
    };
    // a table that ends at −150 m/s² (a1 falls to 0 after its last row)
    let table = PulseShape::Table {
        samples: (0..=500)
            .map(|i| (i as f64 * 1e-4, -150.0 - 0.1 * i as f64))
            .collect(),
    };
    for (name, shape) in [("step trapezoid", step), ("table ending off zero", table)] {
        let rk4 = pulse_angles(shape.clone(), AnalyticMethod::Rk4)
            .unwrap_or_else(|e| panic!("{name}: RK4 runs: {e}"));
        let dop = pulse_angles(shape, AnalyticMethod::Dop853)
            .unwrap_or_else(|e| panic!("{name}: DOP853 runs: {e}"));
        assert_eq!(rk4.len(), dop.len());
        for c in [Channel::Theta2, Channel::Theta3] {
            let worst = rk4
                .iter()
                .zip(&dop)
                .map(|(a, b)| (a.value(c) - b.value(c)).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= ANGLE_TOL_RAD,
                "{name}: {c:?} RK4 against DOP853: {worst:.3e} rad"
            );
            eprintln!("{name}: {c:?} max |RK4 − DOP853| {worst:.3e} rad");
        }
        // and the occupant's energy balance held to RK4's order
        let last = rk4.last().unwrap();
        let first = &rk4[0];
        let balance = (last.energy_j - last.pulse_work_j) - (first.energy_j - first.pulse_work_j);
        eprintln!("{name}: energy balance change {balance:.3e} J");
        assert!(
            balance.abs() < 1e-6,
            "{name}: T + V − W changed by {balance:.3e} J"
        );
    }
}
