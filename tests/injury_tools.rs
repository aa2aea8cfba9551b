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
    assert!(String::from_utf8_lossy(&out.stderr).contains("1000, 600, 180 or 60"));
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
