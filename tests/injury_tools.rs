//! `occupant hic` and `occupant filter` on CSV files, through the binary:
//! the note's HIC test pulses, J211 filtering against the library's filter,
//! and input validation that names the row or the key.

use assert_cmd::Command;
use occupant::injury::cfc::{Cfc, filter};
use std::path::{Path, PathBuf};

/// Within 0.5 % at 10 kHz (the bound for the test pulses).
const HIC_REL_TOL: f64 = 5e-3;

fn occupant() -> Command {
    Command::cargo_bin("occupant").expect("binary is built")
}

/// A CSV of `t_s` and one channel `a`, written into `dir`.
fn write_channel(dir: &Path, name: &str, values: &[f64], dt: f64) -> PathBuf {
    let mut text = String::from("t_s,a,other\n");
    for (k, v) in values.iter().enumerate() {
        text.push_str(&format!("{},{v},{k}\n", k as f64 * dt));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn half_sine(peak: f64, duration_s: f64, pad_s: f64) -> Vec<f64> {
    let n = ((duration_s + 2.0 * pad_s) / 1e-4).round() as usize + 1;
    (0..n)
        .map(|k| {
            let t = k as f64 * 1e-4 - pad_s;
            if (0.0..=duration_s).contains(&t) {
                peak * (std::f64::consts::PI * t / duration_s).sin()
            } else {
                0.0
            }
        })
        .collect()
}

fn hic_json(file: &Path, extra: &[&str]) -> serde_json::Value {
    let out = occupant()
        .args(["hic", file.to_str().unwrap(), "--channel", "a", "--json"])
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn val_hic_of_the_test_pulses() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_channel(dir.path(), "hs.csv", &half_sine(80.0, 0.030, 0.020), 1e-4);
    let j = hic_json(&file, &["--cfc", "none"]);
    for key in [
        "hic15",
        "hic15_t1_s",
        "hic15_t2_s",
        "hic36",
        "hic36_t1_s",
        "hic36_t2_s",
        "a3ms_g",
        "peak_g",
    ] {
        assert!(j[key].is_number(), "--json has {key}");
    }
    let rel = |key: &str, want: f64| (j[key].as_f64().unwrap() / want - 1.0).abs();
    assert!(rel("hic15", 660.4) < HIC_REL_TOL, "HIC15 {}", j["hic15"]);
    assert!(rel("hic36", 712.1) < HIC_REL_TOL, "HIC36 {}", j["hic36"]);
    assert!(rel("peak_g", 80.0) < 1e-9);
    // the same pulse in m/s² gives the same figures
    let si: Vec<f64> = half_sine(80.0, 0.030, 0.020)
        .iter()
        .map(|g| g * 9.80665)
        .collect();
    let file = write_channel(dir.path(), "si.csv", &si, 1e-4);
    let k = hic_json(&file, &["--cfc", "none", "--unit", "m_per_s2"]);
    assert!((k["hic36"].as_f64().unwrap() / j["hic36"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    // CFC 1000 (the default) smooths the pulse a little: HIC within 1 %
    let f = hic_json(
        &write_channel(dir.path(), "hs2.csv", &half_sine(80.0, 0.030, 0.020), 1e-4),
        &[],
    );
    assert!(
        (f["hic36"].as_f64().unwrap() / 712.1 - 1.0).abs() < 1e-2,
        "{}",
        f["hic36"]
    );
    // the plain table names both windows and the 3 ms definition
    let out = occupant()
        .args([
            "hic",
            file.to_str().unwrap(),
            "--channel",
            "a",
            "--unit",
            "m_per_s2",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("HIC15") && text.contains("HIC36") && text.contains("3 ms (cumulative)"),
        "{text}"
    );
}

#[test]
fn filter_writes_the_filtered_channel_and_keeps_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<f64> = (0..2000)
        .map(|k| ((k as f64) * 0.37).sin() + (k as f64 * 0.01))
        .collect();
    let file = write_channel(dir.path(), "in.csv", &values, 1e-4);
    let out = dir.path().join("out.csv");
    occupant()
        .args([
            "filter",
            file.to_str().unwrap(),
            "--cfc",
            "180",
            "--channel",
            "a",
            "-o",
            out.to_str().unwrap(),
        ])
        .assert()
        .success();
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t_s,a,other"));
    let expected = filter(Cfc::Cfc180, 1e-4, &values);
    for (k, line) in lines.enumerate() {
        let f: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        assert!((f[1] - expected[k]).abs() < 1e-12, "row {k}");
        assert_eq!(f[2], k as f64, "other columns unchanged");
    }
}

#[test]
fn bad_inputs_name_the_row_or_the_channel() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "t_s,a\n0,1\n0.0001,2\n0.0003,3\n",
            "row 4",
            "uniformly sampled",
        ),
        (
            "t_s,a\n0,1\n0.0001,2\n0.0001,3\n",
            "row 4",
            "does not increase",
        ),
        (
            "t_s,b\n0,1\n0.0001,2\n0.0002,3\n",
            "no channel `a`",
            "header",
        ),
        (
            "t_s,a\n0,1\n0.001,2\n0.002,3\n",
            "too slow for CFC 1000",
            "Hz",
        ),
    ];
    for (content, first, second) in cases {
        let file = dir.path().join("bad.csv");
        std::fs::write(&file, content).unwrap();
        let out = occupant()
            .args(["hic", file.to_str().unwrap(), "--channel", "a"])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains("bad.csv") && stderr.contains(first) && stderr.contains(second),
            "{stderr}"
        );
    }
    let file = write_channel(dir.path(), "ok.csv", &[1.0; 100], 1e-4);
    let out = occupant()
        .args([
            "hic",
            file.to_str().unwrap(),
            "--channel",
            "a",
            "--cfc",
            "99",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("[possible values: 1000, 600, 180, 60, none]"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let target = dir.path().join("never.csv");
    let out = occupant()
        .args([
            "filter",
            file.to_str().unwrap(),
            "--cfc",
            "60",
            "--channel",
            "zz",
            "-o",
            target.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!target.exists(), "no output on error");
}

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = occupant().args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A CSV of `t_s` at 10 kHz and one column `name`.
fn write_named(dir: &Path, file: &str, name: &str, values: &[f64]) -> PathBuf {
    let mut text = format!("t_s,{name}\n");
    for (k, v) in values.iter().enumerate() {
        text.push_str(&format!("{},{v:e}\n", k as f64 / 1e4));
    }
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path
}

/// Item 11: values whose HIC overflows are an error. Before: 1e308 g gave
/// "HIC15 inf" (JSON null) with exit 0.
#[test]
fn regress_an_overflowing_hic_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_channel(dir.path(), "big.csv", &[1e308; 400], 1e-4);
    for cfc in ["none", "1000"] {
        let (code, stdout, stderr) = run(&[
            "hic",
            file.to_str().unwrap(),
            "--channel",
            "a",
            "--cfc",
            cfc,
            "--json",
        ]);
        assert_eq!(code, Some(2), "--cfc {cfc}: {stdout}{stderr}");
        assert!(
            stderr.contains("overflows a 64-bit float (values up to 1e308)"),
            "{stderr}"
        );
        assert!(stdout.is_empty(), "no figures printed: {stdout}");
    }
    // the filter overflows on alternating extremes: an error, nothing written
    let alternating: Vec<f64> = (0..400)
        .map(|k| if k % 2 == 0 { 1.7e308 } else { -1.7e308 })
        .collect();
    let file = write_channel(dir.path(), "alt.csv", &alternating, 1e-4);
    let out = dir.path().join("out.csv");
    let (code, _, stderr) = run(&[
        "filter",
        file.to_str().unwrap(),
        "--cfc",
        "1000",
        "--channel",
        "a",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("the CFC filter overflows"), "{stderr}");
    assert!(!out.exists());
}

/// Item 11: a NaN is refused by the reader. Before: `filter` turned one
/// NaN into a NaN in every row of the channel.
#[test]
fn regress_filter_refuses_a_nan_instead_of_spreading_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nan.csv");
    let mut text = String::from("t_s,a\n");
    for k in 0..300 {
        text.push_str(&format!(
            "{},{}\n",
            k as f64 / 1e4,
            if k == 5 {
                "NaN".to_owned()
            } else {
                k.to_string()
            }
        ));
    }
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("out.csv");
    let (code, _, stderr) = run(&[
        "filter",
        path.to_str().unwrap(),
        "--cfc",
        "60",
        "--channel",
        "a",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2));
    assert!(
        stderr.contains("nan.csv: row 7, column `a`: \"NaN\" is not finite"),
        "{stderr}"
    );
    assert!(!out.exists());
    // and a channel named twice is an error too
    let file = write_channel(dir.path(), "ok.csv", &[1.0; 300], 1e-4);
    let (code, _, stderr) = run(&[
        "filter",
        file.to_str().unwrap(),
        "--cfc",
        "60",
        "--channel",
        "a",
        "--channel",
        "a",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("--channel a is given twice"), "{stderr}");
}

/// Item 11: a signed channel is warned about. Before: a constant −100 g
/// gave HIC 0 without a word.
#[test]
fn regress_a_negative_only_channel_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_named(dir.path(), "neg.csv", "head_ax_g", &[-100.0; 400]);
    let (code, stdout, stderr) = run(&[
        "hic",
        file.to_str().unwrap(),
        "--channel",
        "head_ax_g",
        "--cfc",
        "none",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains("HIC15 0.0"), "{stdout}");
    assert!(
        stderr.contains("warning: column `head_ax_g` is negative throughout")
            && stderr.contains("give the resultant channel"),
        "{stderr}"
    );
    // a resultant (never negative) gets no warning
    let file = write_named(
        dir.path(),
        "res.csv",
        "head_a_g",
        &half_sine(80.0, 0.030, 0.020),
    );
    let (code, _, stderr) = run(&["hic", file.to_str().unwrap(), "--channel", "head_a_g"]);
    assert_eq!(code, Some(0));
    assert!(stderr.is_empty(), "{stderr}");
}

/// Item 11: the column's unit suffix decides the unit. Before: `--unit`
/// defaulted to g, so a channel in m/s² was read as g (here an 80 g pulse,
/// HIC15 660, came out as 2.0e5).
#[test]
fn regress_the_unit_suffix_decides_when_unit_is_not_given() {
    let dir = tempfile::tempdir().unwrap();
    let pulse = half_sine(80.0, 0.030, 0.020);
    let si: Vec<f64> = pulse.iter().map(|g| g * 9.80665).collect();
    let file = write_named(dir.path(), "si.csv", "head_a_m_per_s2", &si);
    let f = file.to_str().unwrap();
    let json = |extra: &[&str]| -> serde_json::Value {
        let (code, stdout, stderr) =
            run(&[&["hic", f, "--channel", "head_a_m_per_s2", "--json"], extra].concat());
        assert_eq!(code, Some(0), "{stderr}");
        assert!(stderr.is_empty(), "no warning: {stderr}");
        serde_json::from_str(&stdout).unwrap()
    };
    let j = json(&["--cfc", "none"]);
    assert!(
        (j["hic15"].as_f64().unwrap() / 660.4 - 1.0).abs() < HIC_REL_TOL,
        "{j}"
    );
    // --unit that agrees is fine; one that contradicts is an error
    let k = json(&["--cfc", "none", "--unit", "m_per_s2"]);
    assert_eq!(j, k);
    let (code, _, stderr) = run(&["hic", f, "--channel", "head_a_m_per_s2", "--unit", "g"]);
    assert_eq!(code, Some(2));
    assert!(
        stderr.contains(
            "--unit g contradicts the unit suffix of column `head_a_m_per_s2` (_m_per_s2)"
        ),
        "{stderr}"
    );
    // no suffix, no --unit: g, with a warning
    let file = write_channel(dir.path(), "plain.csv", &pulse, 1e-4);
    let (code, _, stderr) = run(&[
        "hic",
        file.to_str().unwrap(),
        "--channel",
        "a",
        "--cfc",
        "none",
    ]);
    assert_eq!(code, Some(0));
    assert!(
        stderr.contains("warning: column `a` has no unit suffix"),
        "{stderr}"
    );
}

/// Item 11: the sample rate is bounded. Before: a 1e-12 s period asked
/// for 288 GB and aborted (exit 134); 1e-300 s panicked (exit 101).
#[test]
fn regress_absurd_sample_rates_are_an_error() {
    let dir = tempfile::tempdir().unwrap();
    for (dt, rate) in [
        (1e-12, "1.000e12 Hz"),
        (1e-300, "1.000e300 Hz"),
        (0.01, "1.000e2 Hz"),
    ] {
        let file = write_channel(dir.path(), "fast.csv", &[50.0; 400], dt);
        for tool in [
            vec![
                "hic",
                file.to_str().unwrap(),
                "--channel",
                "a",
                "--cfc",
                "none",
            ],
            vec![
                "filter",
                file.to_str().unwrap(),
                "--cfc",
                "60",
                "--channel",
                "a",
                "-o",
                "/nonexistent/never.csv",
            ],
        ] {
            let (code, _, stderr) = run(&tool);
            assert_eq!(code, Some(2), "dt {dt}: {stderr}");
            assert!(
                stderr.contains(&format!("sampled at {rate}"))
                    && stderr.contains("outside the 1e3 Hz to 1e6 Hz the tools accept"),
                "dt {dt}: {stderr}"
            );
        }
    }
}

#[test]
fn help_lists_the_classes_and_the_exit_codes() {
    let (_, hic, _) = run(&["hic", "--help"]);
    assert!(
        hic.contains("[possible values: 1000, 600, 180, 60, none]"),
        "{hic}"
    );
    assert!(hic.contains("Exit status: 0 success, 2 error"), "{hic}");
    let (_, filter, _) = run(&["filter", "--help"]);
    assert!(
        filter.contains("[possible values: 1000, 600, 180, 60]"),
        "{filter}"
    );
    assert!(
        filter.contains("Exit status: 0 success, 2 error"),
        "{filter}"
    );
}
