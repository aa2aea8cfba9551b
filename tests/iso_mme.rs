//! ISO-MME datasets: `run --iso-mme` exports, our `hic`, `filter` and
//! `compare` read them back, a pulse table comes from one, and every rule
//! of the reader is refused with exit 2 naming the file and the rule.

use assert_cmd::Command;
use occupant::history::iso_mme::{Header, MmeChannel, MmeTest, read_dataset, write_dataset};
use occupant::history::{Unit, read_csv};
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
