//! ISO-MME datasets: `run --iso-mme` exports, our `hic`, `filter` and
//! `compare` read them back, a pulse table comes from one, and every rule
//! of the reader is refused with exit 2 naming the file and the rule.

use crate::lab_fixtures;

use assert_cmd::Command;
use occupant::history::Unit;
use occupant::io::iso_mme::{Header, MmeChannel, MmeTest, read_dataset, write_dataset};
use occupant::io::read_csv;
use occupant::scenario::{Scenario, VehicleMotion};
use std::path::{Path, PathBuf};

/// Our values are written with every digit ({:e} round trip), so what is
/// read back differs only by the unit conversions' rounding.
const ROUND_TRIP_REL_TOL: f64 = 1e-12;
const G: f64 = 9.80665;

fn occupant() -> Command {
    Command::cargo_bin("occupant").expect("binary is built")
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// `paper_impact` run with `--iso-mme` into `out`.
fn exported(out: &Path) -> PathBuf {
    occupant()
        .args(["run", repo("scenarios/paper_impact.toml").to_str().unwrap()])
        .args(["--out", out.to_str().unwrap(), "--iso-mme"])
        .assert()
        .success();
    out.join("paper_impact")
}

fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "lengths");
    let peak = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs() / peak))
}

#[test]
fn val_round_trip_export_reimport_and_hic_equals_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let folder = exported(&dir.path().join("o"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
            .unwrap();
    for solver in ["analytic", "engine"] {
        let ds = folder.join("iso-mme").join(solver);
        for f in [
            "paper_impact.mme",
            "Channel/paper_impact.chn",
            "Channel/paper_impact.001",
        ] {
            assert!(ds.join(f).is_file(), "{solver}: {f}");
        }
        let csv = read_csv(&folder.join(format!("{solver}.csv"))).unwrap();
        let set = read_dataset(&ds, &[]).unwrap();
        assert_eq!(
            set.times.len(),
            csv.times.len(),
            "{solver}: one row per output time"
        );
        assert!(
            max_rel_diff(&set.times, &csv.times) < 1e-9,
            "{solver}: the implicit time axis is the CSV's"
        );
        let col = |n: &str| csv.column(n).unwrap().to_vec();
        let neg = |n: &str| col(n).iter().map(|v| -v).collect::<Vec<_>>();
        let si = |n: &str| col(n).iter().map(|v| v * G).collect::<Vec<_>>();
        for (code, expected, unit) in [
            ("11HEAD000000ACX0", col("head_ax_m_per_s2"), Unit::MPerS2),
            ("11HEAD000000ACZ0", neg("head_ay_m_per_s2"), Unit::MPerS2),
            ("11HEAD000000ACR0", si("head_a_g"), Unit::MPerS2),
            ("10VEHC0000CGACX0", col("a1_m_per_s2"), Unit::MPerS2),
            ("10VEHC0000CGVEX0", col("v1_m_per_s"), Unit::MPerS),
            ("10VEHC0000CGDSX0", col("x1_m"), Unit::M),
            ("11CHST000000ANY0", neg("theta2_rad"), Unit::Rad),
            ("11CHST000000AVY0", neg("omega2_rad_per_s"), Unit::RadPerS),
            ("11HEAD000000ANY0", neg("theta3_rad"), Unit::Rad),
            ("11HEAD000000AVY0", neg("omega3_rad_per_s"), Unit::RadPerS),
            ("10DASB000000FOR0", col("contact_force_n"), Unit::N),
            ("10DASB000000DSR0", col("penetration_m"), Unit::M),
        ] {
            let got = set.column(code).unwrap();
            let d = max_rel_diff(&expected, got);
            eprintln!("{solver} {code}: max |difference| / peak = {d:e}");
            assert!(d < ROUND_TRIP_REL_TOL, "{solver} {code}: {d:e}");
            assert_eq!(set.unit_of(code), Some(unit), "{solver} {code}: unit");
        }
        // the filtered channels are on the 10 kHz grid; the HIC of ACRA is
        // the summary's
        let out = occupant()
            .args(["hic", ds.to_str().unwrap(), "--channel", "11HEAD000000ACRA"])
            .args(["--cfc", "none", "--json"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for key in ["hic15", "hic36", "peak_g"] {
            let (a, b) = (
                j[key].as_f64().unwrap(),
                summary[solver]["injury"][key].as_f64().unwrap(),
            );
            eprintln!("{solver} {key}: dataset {a}, summary.json {b}");
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "{solver} {key}: {a} from the dataset, {b} in summary.json"
            );
        }
        // compare: our CSV against our dataset, channels under other names
        let cmp = dir.path().join(format!("cmp-{solver}"));
        occupant()
            .args([
                "compare",
                folder.join(format!("{solver}.csv")).to_str().unwrap(),
            ])
            .arg(ds.join("paper_impact.mme"))
            .args(["--channel", "head_a_g=11HEAD000000ACR0"])
            .args(["--channel", "a1_m_per_s2=10VEHC0000CGACX0"])
            .args(["--channel", "x1_m=10VEHC0000CGDSX0"])
            .args(["--max-rel-to-peak", "1e-9", "--out", cmp.to_str().unwrap()])
            .assert()
            .code(0);
    }
}

#[test]
fn filter_on_a_dataset_gives_a_dataset_with_the_class_letter_changed() {
    let dir = tempfile::tempdir().unwrap();
    let ds = small_dataset(dir.path(), |_| {});
    let out = dir.path().join("filtered");
    occupant()
        .args(["filter", ds.to_str().unwrap(), "--cfc", "180"])
        .args(["--channel", "10VEHC0000CGACX0", "-o", out.to_str().unwrap()])
        .assert()
        .success();
    let chn = std::fs::read_to_string(out.join("Channel/t.chn")).unwrap();
    assert!(chn.contains("10VEHC0000CGACXC"), "{chn}");
    assert!(chn.contains("11HEAD000000ACR0"), "{chn}");
    let f = read_dataset(&out, &["10VEHC0000CGACXC".to_owned()]).unwrap();
    let raw = read_dataset(&ds, &["10VEHC0000CGACX0".to_owned()]).unwrap();
    let expected = occupant::injury::cfc::filter(
        occupant::injury::cfc::Cfc::Cfc180,
        1e-4,
        raw.column("10VEHC0000CGACX0").unwrap(),
    );
    let d = max_rel_diff(&expected, f.column("10VEHC0000CGACXC").unwrap());
    assert!(d < ROUND_TRIP_REL_TOL, "filtered values: {d:e}");
    let text = std::fs::read_to_string(out.join("Channel/t.001")).unwrap();
    assert!(text.contains("Channel frequency class     :180"), "{text}");
    // the channel not filtered is copied as it was
    assert_eq!(
        std::fs::read_to_string(out.join("Channel/t.002")).unwrap(),
        std::fs::read_to_string(ds.parent().unwrap().join("Channel/t.002")).unwrap()
    );
}

/// A two-channel dataset `t` at 10 kHz: a half-sine in g and in m/s**2.
fn small_dataset(dir: &Path, edit: impl FnOnce(&mut MmeTest)) -> PathBuf {
    let n = 401;
    let pulse: Vec<f64> = (0..n)
        .map(|k| 30.0 * (std::f64::consts::PI * k as f64 / (n - 1) as f64).sin())
        .collect();
    let mut test = MmeTest {
        name: "t".into(),
        header: Header::default(),
        data_source: "test".into(),
        channels: vec![
            MmeChannel {
                code: "10VEHC0000CGACX0".into(),
                name: "pulse".into(),
                unit: Unit::G,
                cfc: "0",
                t0_s: -0.01,
                dt_s: 1e-4,
                values: pulse.iter().map(|a| -a).collect(),
            },
            MmeChannel {
                code: "11HEAD000000ACR0".into(),
                name: "head".into(),
                unit: Unit::MPerS2,
                cfc: "0",
                t0_s: -0.01,
                dt_s: 1e-4,
                values: pulse.iter().map(|a| a * G).collect(),
            },
        ],
    };
    test.header.set("Data format edition number", "1.6");
    edit(&mut test);
    let folder = dir.join("ds");
    write_dataset(&folder, &test).unwrap();
    folder.join("t.mme")
}

fn replace_in(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{from:?} in {}", path.display());
    std::fs::write(path, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn regress_every_import_rule_exits_2_naming_file_and_rule() {
    type Break = fn(&Path);
    let cases: [(&str, Break, &str, &str); 5] = [
        (
            "NOVALUE",
            |c| replace_in(&c.join("t.002"), "\n0e0\n", "\nNOVALUE\n"),
            "t.002",
            "NOVALUE: a missing sample",
        ),
        (
            "missing channel",
            |_| {},
            "t.chn",
            "no channel `11HEAD000000ACX0`",
        ),
        (
            "unknown unit",
            |c| replace_in(&c.join("t.002"), ":m/s**2", ":furlong/s**2"),
            "t.002",
            "is not one the reader knows",
        ),
        (
            "count",
            |c| {
                replace_in(
                    &c.join("t.002"),
                    "Number of samples           :401",
                    "Number of samples           :400",
                )
            },
            "t.002",
            "but `Number of samples` says 400",
        ),
        (
            "explicit",
            |c| {
                replace_in(
                    &c.join("t.002"),
                    "Reference channel           :implicit",
                    "Reference channel           :explicit\nReference channel name      :11TIME00000000000",
                )
            },
            "t.002",
            "explicit time channel \"11TIME00000000000\" cannot be resolved",
        ),
    ];
    for (what, damage, file, rule) in cases {
        let dir = tempfile::tempdir().unwrap();
        let mme = small_dataset(dir.path(), |_| {});
        damage(&mme.parent().unwrap().join("Channel"));
        let channel = if what == "missing channel" {
            "11HEAD000000ACX0"
        } else {
            "11HEAD000000ACR0"
        };
        let out = occupant()
            .args(["hic", mme.to_str().unwrap(), "--channel", channel])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{what}: {stderr}");
        assert!(
            stderr.contains(file) && stderr.contains(rule),
            "{what}: {stderr}"
        );
    }
}

#[test]
fn val_a_pulse_from_a_dataset_equals_the_same_pulse_from_a_csv_table() {
    let dir = tempfile::tempdir().unwrap();
    let csv = repo("scenarios/pulses/barrier_like.csv");
    let series = read_csv(&csv).unwrap();
    let values = series.column("a1_m_per_s2").unwrap();
    // written in g, so the reader must convert
    let test = MmeTest {
        name: "x".into(),
        header: Header::default(),
        data_source: "test".into(),
        channels: vec![MmeChannel {
            code: "10VEHC0000CGACX0".into(),
            name: "pulse".into(),
            unit: Unit::G,
            cfc: "0",
            t0_s: series.times[0],
            dt_s: 1e-4,
            values: values.iter().map(|a| a / G).collect(),
        }],
    };
    write_dataset(dir.path(), &test).unwrap();
    std::fs::copy(&csv, dir.path().join("barrier_like.csv")).unwrap();
    let text = std::fs::read_to_string(repo("scenarios/pulse_table.toml")).unwrap();
    let from_csv = text.replace("pulses/barrier_like.csv", "barrier_like.csv");
    let from_mme = text
        .replace("\"pulses/barrier_like.csv\"", "\"x.mme\"")
        .replace("column = \"a1_m_per_s2\"", "column = \"10VEHC0000CGACX0\"")
        .replace("unit = \"m_per_s2\"\n", "");
    std::fs::write(dir.path().join("a.toml"), from_csv).unwrap();
    std::fs::write(dir.path().join("b.toml"), &from_mme).unwrap();
    let a = Scenario::load(&dir.path().join("a.toml")).unwrap();
    let b = Scenario::load(&dir.path().join("b.toml")).unwrap();
    let samples = |s: &Scenario| match &s.vehicle.motion {
        VehicleMotion::Pulse(occupant::scenario::PulseShape::Table { samples }) => samples.clone(),
        other => panic!("not a table: {other:?}"),
    };
    let (pa, pb) = (samples(&a), samples(&b));
    assert_eq!(pa.len(), pb.len());
    let peak = pa.iter().fold(0.0f64, |m, p| m.max(p.1.abs()));
    let worst = pa.iter().zip(&pb).fold(0.0f64, |m, (x, y)| {
        m.max((x.1 - y.1).abs()).max((x.0 - y.0).abs())
    });
    eprintln!("pulse from the dataset: max |difference| {worst:e} m/s² (peak {peak})");
    assert!(worst <= 1e-12 * peak, "{worst:e}");
    // a unit key beside a dataset is refused
    std::fs::write(
        dir.path().join("c.toml"),
        from_mme.replace("column = ", "unit = \"g\"\ncolumn = "),
    )
    .unwrap();
    let e = Scenario::load(&dir.path().join("c.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("unit") && e.contains("ISO-MME"), "{e}");
}

#[test]
fn time_columns_named_time_s_and_t_ms_are_read_with_time() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = String::from("time_s,a_g\n");
    let mut ms = String::from("t_ms,a_g\n");
    for k in 0..=600 {
        let t = k as f64 * 1e-4;
        let a = if (0.01..=0.04).contains(&t) {
            80.0 * (std::f64::consts::PI * (t - 0.01) / 0.03).sin()
        } else {
            0.0
        };
        s.push_str(&format!("{t},{a}\n"));
        ms.push_str(&format!("{},{a}\n", k as f64 * 0.1));
    }
    std::fs::write(dir.path().join("s.csv"), s).unwrap();
    std::fs::write(dir.path().join("ms.csv"), ms).unwrap();
    let hic = |file: &str, time: &str| -> f64 {
        let out = occupant()
            .arg("hic")
            .arg(dir.path().join(file))
            .args([
                "--channel",
                "a_g",
                "--time",
                time,
                "--cfc",
                "none",
                "--json",
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        j["hic15"].as_f64().unwrap()
    };
    let (a, b) = (hic("s.csv", "time_s"), hic("ms.csv", "t_ms"));
    assert!((a - 660.4).abs() < 3.3, "HIC15 of 80 g, 30 ms: {a}");
    assert!((a - b).abs() < 1e-6 * a, "s {a} and ms {b}");
    // without --time, the file has no t_s: refused naming the flag
    let out = occupant()
        .arg("hic")
        .arg(dir.path().join("s.csv"))
        .args(["--channel", "a_g"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--time"));
}

#[test]
fn check_with_iso_mme_writes_a_dataset_per_case_and_solver() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let run = occupant()
        .args([
            "check",
            repo("scenarios/paper_impact.toml").to_str().unwrap(),
        ])
        .args(["--out", out.to_str().unwrap(), "--iso-mme", "--jobs", "1"])
        .output()
        .unwrap();
    // 0 or 1 by the case's verdict; either way the case ran and wrote
    assert!(
        matches!(run.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for solver in ["analytic", "engine"] {
        let ds = out.join("paper_impact/iso-mme").join(solver);
        let set = read_dataset(&ds, &["11HEAD000000ACRA".to_owned()]).unwrap();
        assert!(
            set.times.len() > 100,
            "{solver}: {} samples",
            set.times.len()
        );
    }
}

// ---- issue 21: datasets as labs write them (tests/fixtures/lab) ----

/// `occupant ARGS`: (exit code, stdout, stderr).
fn run_tool(args: &[&str]) -> (Option<i32>, String, String) {
    let out = occupant().args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
#[ignore = "writes tests/fixtures/lab: run to regenerate the fixtures"]
fn regenerate_lab_fixtures() {
    let root = lab_fixtures::fixtures();
    let _ = std::fs::remove_dir_all(&root);
    for (p, bytes) in lab_fixtures::all_files() {
        let target = root.join(p);
        std::fs::create_dir_all(target.parent().unwrap()).unwrap();
        std::fs::write(target, bytes).unwrap();
    }
}

#[test]
fn regress_lab_fixtures_are_what_the_generator_writes() {
    for (p, bytes) in lab_fixtures::all_files() {
        let committed = std::fs::read(lab_fixtures::fixtures().join(&p))
            .unwrap_or_else(|e| panic!("{}: {e} (regenerate the fixtures)", p.display()));
        assert!(
            committed == bytes,
            "{}: differs from the generator's",
            p.display()
        );
    }
    // the ways of writing the fixtures claim, there
    let f = |p: &str| std::fs::read(lab_fixtures::fixtures().join(p)).unwrap();
    assert!(f("LAB01/LAB01.mme").starts_with(b"\xEF\xBB\xBF"));
    assert!(
        f("LAB01/Channel/LAB01.002")
            .windows(2)
            .any(|w| w == b"\r\n")
    );
    assert!(!f("LAB01/Channel/LAB01.004").contains(&b'\r'));
    assert!(std::str::from_utf8(&f("LAB01/Channel/LAB01.003")).is_err());
    assert!(f("LAB01/Channel/LAB01.chn").contains(&b'\t'));
}

#[test]
fn regress_encodings_utf8_bom_or_windows_1252_and_unused_channels_do_not_fail() {
    use occupant::io::iso_mme::{Dataset, Encoding};
    let dir = tempfile::tempdir().unwrap();
    let ds = lab_fixtures::copy("LAB01", dir.path());
    let mut set = Dataset::open(&ds).unwrap();
    // the windows-1252 chest channel reads, its name and unit as written
    let (_, text, raw) = set.raw_channel("11CHST0000H3DSXC").unwrap();
    assert_eq!(text.encoding, Encoding::Windows1252);
    assert_eq!(
        raw.header.get("Name of the channel"),
        Some("Brustkorb Eindrückung X (µm)")
    );
    let chest = set.stated("11CHST0000H3DSXC").unwrap();
    assert_eq!(chest.unit_text, "µm");
    assert_eq!(chest.unit, Some(Unit::Um));
    assert_eq!(chest.values.len(), lab_fixtures::N);
    // a BOM is not part of the first name
    let (_, text, raw) = set.raw_channel("11HEAD0000H3ACZP").unwrap();
    assert!(text.bom);
    assert_eq!(raw.header.lines[0].0, "Name of the channel");
    // the test header (BOM, CRLF, `ö`) is read; the NOVALUE samples of the
    // neck channel and the chest's encoding stop no command on other ones
    let out = dir.path().join("filtered");
    let (code, _, err) = run_tool(&[
        "filter",
        s(&ds),
        "--cfc",
        "1000",
        "--channel",
        "11HEAD0000H3ACXP",
        "-o",
        s(&out),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = run_tool(&["hic", s(&ds), "--channel", "11HEAD0000H3ACRA", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    // the neck channel itself, used, is refused with its line
    let (code, _, err) = run_tool(&["hic", s(&ds), "--channel", "11NECKUP00H3FOXB"]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("LAB01.006") && err.contains("NOVALUE"),
        "{err}"
    );
}

#[test]
fn regress_units_know_the_iso_13499_and_export_spellings() {
    for (text, unit) in [
        ("µm", Unit::Um),
        ("μm", Unit::Um),
        ("um", Unit::Um),
        ("mm", Unit::Mm),
        ("m", Unit::M),
        ("g", Unit::G),
        ("G", Unit::G),
        ("m/s**2", Unit::MPerS2),
        ("m/s^2", Unit::MPerS2),
        ("N", Unit::N),
        ("kN", Unit::KN),
        ("Nm", Unit::Nm),
        ("N*m", Unit::Nm),
        ("N.m", Unit::Nm),
        ("deg", Unit::Deg),
        ("rad", Unit::Rad),
        ("deg/s", Unit::DegPerS),
        ("rad/s", Unit::RadPerS),
        ("km/h", Unit::KmPerH),
        ("m/s", Unit::MPerS),
        ("s", Unit::S),
        ("ms", Unit::Ms),
        ("kg", Unit::Kg),
    ] {
        assert_eq!(Unit::from_mme(text), Some(unit), "{text}");
    }
    // SI factors against their definitions
    assert_eq!(Unit::Um.factor_to(Unit::Mm), Some(1e-3));
    assert_eq!(Unit::KmPerH.factor_to(Unit::MPerS), Some(1.0 / 3.6));
    assert_eq!(Unit::Nm.factor_to(Unit::KN), None);
    let dir = tempfile::tempdir().unwrap();
    let ds = lab_fixtures::copy("LAB01", dir.path());
    // µm read by compare (the chest, same in both)
    let lab02 = lab_fixtures::copy("LAB02", dir.path());
    let (code, _, err) = run_tool(&[
        "compare",
        s(&ds),
        s(&lab02),
        "--channel",
        "11CHST0000H3DSXC",
        "--out",
        s(&dir.path().join("c")),
    ]);
    assert_eq!(code, Some(0), "{err}");
    // an unknown unit: refused only where needed, naming channel and unit
    replace_in(&ds.join("Channel/LAB01.007"), ":g\r\n", ":furlong\r\n");
    let (code, _, err) = run_tool(&[
        "filter",
        s(&ds),
        "--cfc",
        "180",
        "--channel",
        "11HEAD0000H3ACYC",
        "-o",
        s(&dir.path().join("f")),
    ]);
    assert_eq!(code, Some(0), "filter needs no unit: {err}");
    let (code, _, err) = run_tool(&[
        "hic",
        s(&ds),
        "--channel",
        "11HEAD0000H3ACYC",
        "--cfc",
        "none",
    ]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("11HEAD0000H3ACYC") && err.contains("\"furlong\""),
        "{err}"
    );
    // compare needs it against a channel in g, not against itself
    for (pair, expected) in [
        ("11HEAD0000H3ACYC=11HEAD0000H3ACXP", Some(2)),
        ("11HEAD0000H3ACYC", Some(0)),
    ] {
        let (code, _, err) = run_tool(&[
            "compare",
            s(&ds),
            s(&ds),
            "--channel",
            pair,
            "--out",
            s(&dir.path().join("c2")),
        ]);
        assert_eq!(code, expected, "{pair}: {err}");
        if expected == Some(2) {
            assert!(
                err.contains("`11HEAD0000H3ACYC`") && err.contains("\"furlong\""),
                "{err}"
            );
        }
    }
}

#[test]
fn regress_explicit_and_implicit_time_axes_on_one_grid_are_one() {
    use occupant::io::{ReadOptions, read_history};
    let dir = tempfile::tempdir().unwrap();
    let ds = lab_fixtures::copy("LAB01", dir.path());
    // .002 refers to the time channel, .004 is implicit: one axis
    let codes = vec!["11HEAD0000H3ACXP".to_owned(), "11HEAD0000H3ACZP".to_owned()];
    let h = read_history(
        &ds,
        &ReadOptions {
            channels: codes.clone(),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(h.series.times.len(), lab_fixtures::N);
    for (k, t) in h.series.times.iter().enumerate() {
        let implicit = lab_fixtures::T0_S + k as f64 * lab_fixtures::DT_S;
        assert!(
            (t - implicit).abs() <= 1e-6 * lab_fixtures::DT_S,
            "sample {k}"
        );
    }
    let lab02 = lab_fixtures::copy("LAB02", dir.path());
    let (code, _, err) = run_tool(&[
        "compare",
        s(&ds),
        s(&lab02),
        "--channel",
        "11HEAD0000H3ACXP",
        "--channel",
        "11HEAD0000H3ACZP",
        "--max-abs",
        "11HEAD0000H3ACXP=2",
        "--max-abs",
        "11HEAD0000H3ACZP=2",
        "--out",
        s(&dir.path().join("c")),
    ]);
    assert_eq!(code, Some(0), "{err}");
    // a grid one sample off is another axis
    replace_in(
        &ds.join("Channel/LAB01.004"),
        "Time of first sample        :-0.0005",
        "Time of first sample        :-0.0004",
    );
    let e = read_history(
        &ds,
        &ReadOptions {
            channels: codes,
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("different time axes"), "{e}");
}

/// LAB01 with its channel list's line for `.005` replaced by `line`.
fn with_list_line(dir: &Path, line: &str) -> PathBuf {
    let ds = lab_fixtures::copy("LAB01", dir);
    let chn = ds.join("Channel/LAB01.chn");
    let text = std::fs::read_to_string(&chn).unwrap();
    let text: String = text
        .split_inclusive('\n')
        .map(|l| {
            if l.starts_with("Name of channel 005") {
                format!("{line}\r\n")
            } else {
                l.to_owned()
            }
        })
        .collect();
    std::fs::write(&chn, text).unwrap();
    ds
}

#[test]
fn regress_filter_channel_number_path_traversal() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim.txt");
    std::fs::write(&victim, "keep me").unwrap();
    for number in ["x/../../../victim.txt", "05", "0005", "000", "1e2", "٠٠٥"] {
        let work = tempfile::tempdir_in(dir.path()).unwrap();
        let ds = with_list_line(
            work.path(),
            &format!("Name of channel {number}\t:11HEAD0000H3ACRA / other"),
        );
        // the dataset supplies a file where the traversal would land
        std::fs::create_dir_all(ds.join("Channel/LAB01.x")).unwrap();
        for args in [
            vec![
                "filter",
                s(&ds),
                "--cfc",
                "60",
                "--channel",
                "11HEAD0000H3ACRA",
                "-o",
            ],
            vec!["hic", s(&ds), "--channel", "11HEAD0000H3ACRA"],
        ] {
            let out = work.path().join("out");
            let mut args = args.clone();
            if args[0] == "filter" {
                args.push(s(&out));
            }
            let (code, _, err) = run_tool(&args);
            assert_eq!(code, Some(2), "{number}: {err}");
            assert!(
                err.contains("LAB01.chn")
                    && err.contains("line 7")
                    && err.contains("not three digits"),
                "{number}: {err}"
            );
        }
    }
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
}

#[test]
fn regress_channel_code_listed_twice() {
    let dir = tempfile::tempdir().unwrap();
    let ds = with_list_line(
        dir.path(),
        "Name of channel 005\t\t:11HEAD0000H3ACXP / Head acceleration X again",
    );
    let (code, _, err) = run_tool(&["hic", s(&ds), "--channel", "11HEAD0000H3ACXP"]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("`11HEAD0000H3ACXP`") && err.contains("line 7") && err.contains("line 4"),
        "{err}"
    );
}

#[test]
fn regress_implicit_time_axis_that_does_not_increase() {
    let dir = tempfile::tempdir().unwrap();
    let ds = lab_fixtures::copy("LAB01", dir.path());
    let ch = ds.join("Channel/LAB01.005");
    replace_in(
        &ch,
        "Time of first sample        :-0.0005",
        "Time of first sample        :1e12",
    );
    replace_in(
        &ch,
        "Sampling interval           :0.0001",
        "Sampling interval           :1e-5",
    );
    let (code, _, err) = run_tool(&[
        "hic",
        s(&ds),
        "--channel",
        "11HEAD0000H3ACRA",
        "--cfc",
        "none",
    ]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("LAB01.005") && err.contains("does not strictly increase"),
        "{err}"
    );
}

/// Before: `filter` wrote, with exit 0, datasets that state what is not so
/// or that its own reader refuses: a channel at CFC 180 filtered at 1000
/// came out coded `…A`, class 1000 (and `hic` then took it as CFC 1000,
/// unfiltered again, without a word); a channel renamed onto another's code
/// (`…XP` at 1000 beside an `…XA`) gave a list with one code twice; the time
/// channel renamed left every explicit channel's reference dangling. Each
/// is refused now, naming the channel, and nothing is written.
#[test]
fn regress_filter_never_writes_a_false_class_or_an_unreadable_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let ds = lab_fixtures::copy("LAB01", dir.path());
    let collide = dir.path().join("collide");
    std::fs::create_dir(&collide).unwrap();
    let collide = lab_fixtures::copy("LAB01", &collide);
    for f in ["Channel/LAB01.chn", "Channel/LAB01.005"] {
        replace_in(&collide.join(f), "11HEAD0000H3ACRA", "11HEAD0000H3ACXA");
    }
    for (input, cfc, channel, said) in [
        (&ds, "1000", "11HEAD0000H3ACYC", "already at CFC 180"),
        (&ds, "600", "11HEAD0000H3ACYC", "already at CFC 180"),
        (&ds, "1000", "11TIRS000000TIRP", "time channel"),
        (&collide, "1000", "11HEAD0000H3ACXP", "11HEAD0000H3ACXA"),
    ] {
        let out = dir.path().join("out");
        let (code, _, err) = run_tool(&[
            "filter",
            s(input),
            "--cfc",
            cfc,
            "--channel",
            channel,
            "-o",
            s(&out),
        ]);
        assert_eq!(code, Some(2), "{channel} at {cfc}: {err}");
        assert!(err.contains(channel) && err.contains(said), "{err}");
        assert!(!out.exists(), "nothing written");
    }
    // filtering to a class at or below the stated one stays allowed, and
    // what it writes reads back
    let out = dir.path().join("ok");
    let (code, _, err) = run_tool(&[
        "filter",
        s(&ds),
        "--cfc",
        "60",
        "--channel",
        "11HEAD0000H3ACYC",
        "--channel",
        "11HEAD0000H3ACXP",
        "-o",
        s(&out),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = run_tool(&[
        "hic",
        s(&out),
        "--channel",
        "11HEAD0000H3ACYD",
        "--cfc",
        "none",
    ]);
    assert_eq!(code, Some(0), "{err}");
}

/// Before: a channel code or a unit with control characters (an escape
/// sequence, a bell) was read, echoed raw to the terminal, and written into
/// `junit.xml` (which then was not well-formed XML: the CI's gate could not
/// read it), `report.html` and the SVG figures. A code is refused with its
/// line, a used channel's unit with its field, as the CSV reader refuses a
/// column name with a control character.
#[test]
fn regress_control_characters_in_a_code_or_a_unit_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let ds = with_list_line(
        dir.path(),
        "Name of channel 005\t\t:11HEAD\u{1b}[31m\u{7}RA / Head",
    );
    let out = dir.path().join("c");
    let (code, _, err) = run_tool(&[
        "compare",
        s(&ds),
        s(&ds),
        "--channel",
        "11HEAD0000H3ACXP",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("line 7") && err.contains("control character"),
        "{err}"
    );
    assert!(
        !err.contains('\u{1b}'),
        "nothing raw on the terminal: {err:?}"
    );
    assert!(!out.exists());
    let dir = tempfile::tempdir().unwrap();
    let ds = lab_fixtures::copy("LAB01", dir.path());
    replace_in(&ds.join("Channel/LAB01.005"), ":g\r\n", ":g\u{1b}[2J\r\n");
    let (code, _, err) = run_tool(&[
        "compare",
        s(&ds),
        s(&ds),
        "--channel",
        "11HEAD0000H3ACRA",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("11HEAD0000H3ACRA") && err.contains("`Unit`"),
        "{err}"
    );
    assert!(!err.contains('\u{1b}'), "{err:?}");
    assert!(!out.exists());
    // a channel the command does not use stops nothing
    let (code, _, err) = run_tool(&["hic", s(&ds), "--channel", "11HEAD0000H3ACXP"]);
    assert_eq!(code, Some(0), "{err}");
}

/// Before: each channel on an explicit time axis read its time channel
/// again, and counted it again against the 64 MiB a dataset may hold: a
/// 20 MB lab dataset (28 channels of 300 000 samples on one time channel)
/// was refused as "more than the 67108864 bytes a dataset may have", the
/// time channel said to be unresolvable. A time channel is read once.
#[test]
fn regress_an_explicit_time_channel_is_read_and_counted_once() {
    use occupant::io::iso_mme::Dataset;
    let dir = tempfile::tempdir().unwrap();
    let ds = dir.path().join("ds");
    std::fs::create_dir_all(ds.join("Channel")).unwrap();
    let (n, m) = (300_000usize, 28usize);
    std::fs::write(ds.join("T.mme"), "Data format edition number  :1.6\n").unwrap();
    let mut chn = format!("Number of channels          :{}\n", m + 1);
    chn.push_str("Name of channel 001         :11TIRS000000TIRP / Time\n");
    let codes: Vec<String> = (0..m).map(|i| format!("11HEAD00{i:02}H3ACXP")).collect();
    for (i, code) in codes.iter().enumerate() {
        chn.push_str(&format!(
            "Name of channel {:03}         :{code} / x\n",
            i + 2
        ));
    }
    std::fs::write(ds.join("Channel/T.chn"), chn).unwrap();
    let mut time = format!("Unit                        :s\nNumber of samples           :{n}\n");
    for k in 0..n {
        time.push_str(&format!("{:.5}\n", k as f64 * 1e-5));
    }
    std::fs::write(ds.join("Channel/T.001"), time).unwrap();
    let mut values = format!(
        "Unit                        :g\nReference channel           :explicit\nReference channel name      :11TIRS000000TIRP\nNumber of samples           :{n}\n"
    );
    values.push_str(&"1\n".repeat(n));
    for i in 0..m {
        std::fs::write(ds.join(format!("Channel/T.{:03}", i + 2)), &values).unwrap();
    }
    let mut set = Dataset::open(&ds).unwrap();
    let series = set.read_stated(&codes).unwrap();
    assert_eq!(series.channels.len(), m);
    assert_eq!(series.times.len(), n);
    assert!((series.times[n - 1] - (n - 1) as f64 * 1e-5).abs() < 1e-12);
}
