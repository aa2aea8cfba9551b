//! `occupant hic` and `occupant filter` on CSV files, through the binary:
//! the note's HIC test pulses, J211 filtering against the library's filter,
//! and input validation that names the row or the key.

use crate::lab_fixtures;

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

// ---- issue 21 (the user's own data) and issue 20 (hic of axes) ----

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// `occupant hic ARGS --json`, which must succeed: the JSON and stderr.
fn hic_of(args: &[&str]) -> (serde_json::Value, String) {
    let (code, out, err) = run(&[&["hic"], args, &["--json"]].concat());
    assert_eq!(code, Some(0), "hic {args:?}: {err}");
    (serde_json::from_str(&out).unwrap(), err)
}

fn f(j: &serde_json::Value, key: &str) -> f64 {
    j[key].as_f64().unwrap_or_else(|| panic!("{key} in {j}"))
}

/// Chou & Nyquist: a half-sine A·sin(πt/T) has HIC36 = 0.4146·A^2.5·T.
fn half_sine_hic36(peak_g: f64, duration_s: f64) -> f64 {
    0.4146 * peak_g.powf(2.5) * duration_s
}

#[test]
fn regress_hic_does_not_filter_a_cfc_1000_channel_again() {
    let dir = tempfile::tempdir().unwrap();
    let ds = lab_fixtures::copy("LAB01", dir.path());
    // letter A and class 1000: used as it is
    let (auto, _) = hic_of(&[p(&ds), "--channel", "11HEAD0000H3ACRA"]);
    let (none, _) = hic_of(&[p(&ds), "--channel", "11HEAD0000H3ACRA", "--cfc", "none"]);
    for key in ["hic15", "hic36", "a3ms_g", "peak_g"] {
        assert_eq!(f(&auto, key), f(&none, key), "{key}: not filtered again");
    }
    assert_eq!(auto["filtering"][0]["stated"], "CFC 1000");
    assert_eq!(auto["filtering"][0]["applied"], "none");
    let expected = half_sine_hic36(lab_fixtures::PEAK_G, lab_fixtures::PULSE_S);
    assert!(
        (f(&auto, "hic36") - expected).abs() <= HIC_REL_TOL * expected,
        "HIC36 {} against Chou & Nyquist's {expected}",
        f(&auto, "hic36")
    );
    // filtering it again moves the figures: what the default did before
    let (again, err) = hic_of(&[p(&ds), "--channel", "11HEAD0000H3ACRA", "--cfc", "1000"]);
    assert!(err.contains("at CFC 1000 already"), "{err}");
    assert_ne!(f(&again, "a3ms_g"), f(&auto, "a3ms_g"));
    // unfiltered (P): filtered at CFC 1000, the output says so
    let (raw, _) = hic_of(&[p(&ds), "--channel", "11HEAD0000H3ACXP"]);
    assert_eq!(raw["filtering"][0]["stated"], "unfiltered");
    assert_eq!(raw["filtering"][0]["applied"], "CFC 1000");
    let (code, out, _) = run(&["hic", p(&ds), "--channel", "11HEAD0000H3ACXP"]);
    assert_eq!(code, Some(0));
    assert!(out.contains("filter applied: CFC 1000"), "{out}");
    // another class: refused with the reason, forced by --cfc none
    let (code, _, err) = run(&["hic", p(&ds), "--channel", "11HEAD0000H3ACYC"]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("CFC 180, not CFC 1000") && err.contains("--cfc none"),
        "{err}"
    );
    let (_, err) = hic_of(&[p(&ds), "--channel", "11HEAD0000H3ACYC", "--cfc", "none"]);
    assert!(
        err.contains("warning:") && err.contains("(CFC 180)"),
        "{err}"
    );
    // a CSV column states no class: filtered at CFC 1000
    let csv = write_channel(dir.path(), "a.csv", &half_sine(80.0, 0.030, 0.020), 1e-4);
    let (j, _) = hic_of(&[p(&csv), "--channel", "a"]);
    assert_eq!(j["filtering"][0]["applied"], "CFC 1000");
}

#[test]
fn regress_hic_unit_agreeing_with_the_dataset_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let ds = lab_fixtures::copy("LAB01", dir.path());
    let (with, _) = hic_of(&[p(&ds), "--channel", "11HEAD0000H3ACRA", "--unit", "g"]);
    let (without, _) = hic_of(&[p(&ds), "--channel", "11HEAD0000H3ACRA"]);
    assert_eq!(f(&with, "hic36"), f(&without, "hic36"));
    let (code, _, err) = run(&[
        "hic",
        p(&ds),
        "--channel",
        "11HEAD0000H3ACRA",
        "--unit",
        "m_per_s2",
    ]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("contradicts") && err.contains("\"g\""),
        "{err}"
    );
}

#[test]
fn regress_filter_checks_the_channels_it_copies() {
    let dir = tempfile::tempdir().unwrap();
    let ds = lab_fixtures::copy("LAB01", dir.path());
    let neck = ds.join("Channel/LAB01.006");
    let text = std::fs::read_to_string(&neck).unwrap();
    // the first value line after the header: a number made text
    let broken = text.replacen("\r\n0.000\r\n", "\r\n0.0x0\r\n", 1);
    assert_ne!(broken, text);
    std::fs::write(&neck, broken).unwrap();
    let out = dir.path().join("out");
    let (code, _, err) = run(&[
        "filter",
        p(&ds),
        "--cfc",
        "1000",
        "--channel",
        "11HEAD0000H3ACXP",
        "-o",
        p(&out),
    ]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("LAB01.006") && err.contains("\"0.0x0\"") && err.contains("line 17"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");
}

#[test]
fn regress_filter_on_a_dataset_keeps_its_format() {
    let dir = tempfile::tempdir().unwrap();
    let ds = lab_fixtures::copy("LAB01", dir.path());
    let out = dir.path().join("out");
    let (code, _, err) = run(&[
        "filter",
        p(&ds),
        "--cfc",
        "1000",
        "--channel",
        "11HEAD0000H3ACXP",
        "--channel",
        "11HEAD0000H3ACZP",
        "-o",
        p(&out),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let read = |root: &Path, f: &str| std::fs::read(root.join(f)).unwrap();
    // every other file byte for byte (the windows-1252 chest, the BOM test
    // header, the NOVALUE neck)
    for f in [
        "LAB01.mme",
        "Channel/LAB01.001",
        "Channel/LAB01.003",
        "Channel/LAB01.005",
        "Channel/LAB01.006",
        "Channel/LAB01.007",
    ] {
        assert!(read(&ds, f) == read(&out, f), "{f} copied byte for byte");
    }
    // the list: only the two codes' letters change
    let lines = |root: &Path, f: &str| -> Vec<String> {
        String::from_utf8(read(root, f))
            .unwrap()
            .split_inclusive('\n')
            .map(str::to_owned)
            .collect()
    };
    let (before, after) = (
        lines(&ds, "Channel/LAB01.chn"),
        lines(&out, "Channel/LAB01.chn"),
    );
    assert_eq!(before.len(), after.len());
    for (b, a) in before.iter().zip(&after) {
        let expected = b
            .replace("11HEAD0000H3ACXP", "11HEAD0000H3ACXA")
            .replace("11HEAD0000H3ACZP", "11HEAD0000H3ACZA");
        assert_eq!(*a, expected);
    }
    for (file, eol, bom) in [
        ("Channel/LAB01.002", "\r\n", false),
        ("Channel/LAB01.004", "\n", true),
    ] {
        let a = read(&out, file);
        assert_eq!(a.starts_with(b"\xEF\xBB\xBF"), bom, "{file}: BOM kept");
        let (b, a) = (lines(&ds, file), lines(&out, file));
        assert_eq!(b.len(), a.len(), "{file}: as many lines");
        // the first line's colon stays in its column (the BOM is not padding)
        assert_eq!(
            b[0].find(':'),
            a[0].find(':'),
            "{file}: {:?} / {:?}",
            b[0],
            a[0]
        );
        let mut input = Vec::new();
        let mut output = Vec::new();
        for (lb, la) in b.iter().zip(&a) {
            assert!(
                la.ends_with(eol) && !la[..la.len() - eol.len()].contains('\r'),
                "{file}: {la:?}"
            );
            match (lb.split_once(':'), la.split_once(':')) {
                (Some((nb, vb)), Some((na, va))) => {
                    assert_eq!(nb, na, "{file}: padding kept");
                    match nb.trim() {
                        "Channel code" => assert!(va.trim().ends_with('A'), "{va}"),
                        "Channel frequency class" => assert_eq!(va.trim(), "1000"),
                        _ => assert_eq!(vb, va, "{file}: header line {nb:?} kept"),
                    }
                }
                (None, None) => {
                    let (vb, va) = (lb.trim(), la.trim());
                    // 4 decimals in, 4 decimals out
                    assert_eq!(va.split_once('.').map(|x| x.1.len()), Some(4), "{va}");
                    input.push(vb.parse::<f64>().unwrap());
                    output.push(va.parse::<f64>().unwrap());
                }
                _ => panic!("{file}: header and values in the same places: {lb:?} / {la:?}"),
            }
        }
        let expected = filter(Cfc::Cfc1000, lab_fixtures::DT_S, &input);
        for (k, (o, e)) in output.iter().zip(&expected).enumerate() {
            assert!(
                (o - e).abs() <= 0.5e-4 + 1e-12,
                "{file}: sample {k}: {o} against {e}"
            );
        }
    }
}

#[test]
fn regress_hic_on_own_csv_picks_the_filtered_axes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_impact.toml");
    let (code, _, err) = run(&[
        "run",
        p(&scenario),
        "--out",
        p(&out),
        "--solver",
        "analytic",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let folder = out.join("paper_impact");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
            .unwrap();
    let injury = &summary["analytic"]["injury"];
    let (j, _) = hic_of(&[p(&folder.join("analytic.csv")), "--channel", "head_a_g"]);
    assert_eq!(j["computed_from"], "axes");
    assert!(
        j["note"].as_str().unwrap().contains("head_ax_m_per_s2"),
        "{j}"
    );
    for key in ["hic15", "hic36", "a3ms_g", "peak_g"] {
        let (a, b) = (f(&j, key), f(injury, key));
        assert!(
            (a - b).abs() <= 1e-6 * b.abs(),
            "{key}: hic on the CSV {a}, the run's {b}"
        );
    }
}

#[test]
fn val_hic_of_two_or_three_axes_is_the_resultant_of_the_filtered_axes() {
    let dir = tempfile::tempdir().unwrap();
    let hs = half_sine(80.0, 0.030, 0.020);
    let (ux, uy, uz) = (0.48, 0.6, 0.64);
    let mut text = String::from("t_s,ax_g,ay_g,az_g,r_g\n");
    for (k, v) in hs.iter().enumerate() {
        text.push_str(&format!(
            "{},{:e},{:e},{:e},{v:e}\n",
            k as f64 * 1e-4,
            ux * v,
            -uy * v,
            uz * v
        ));
    }
    let csv = dir.path().join("axes.csv");
    std::fs::write(&csv, text).unwrap();
    let (axes, _) = hic_of(&[
        p(&csv),
        "--channel",
        "ax_g",
        "--channel",
        "ay_g",
        "--channel",
        "az_g",
    ]);
    assert_eq!(axes["computed_from"], "axes");
    let (one, _) = hic_of(&[p(&csv), "--channel", "r_g"]);
    let expected = half_sine_hic36(80.0, 0.030);
    assert!(
        (f(&axes, "hic36") - expected).abs() <= HIC_REL_TOL * expected,
        "HIC36 of the axes {} against Chou & Nyquist's {expected}",
        f(&axes, "hic36")
    );
    // the filter is linear: the filtered axes' resultant is the filtered
    // magnitude
    for key in ["hic15", "hic36", "peak_g"] {
        let (a, b) = (f(&axes, key), f(&one, key));
        assert!((a - b).abs() <= 1e-6 * b, "{key}: axes {a}, resultant {b}");
    }
    // on a dataset: the unfiltered X and Z against the lab's own resultant
    let ds = lab_fixtures::copy("LAB01", dir.path());
    let (xz, _) = hic_of(&[
        p(&ds),
        "--channel",
        "11HEAD0000H3ACXP",
        "--channel",
        "11HEAD0000H3ACZP",
    ]);
    let (lab, _) = hic_of(&[p(&ds), "--channel", "11HEAD0000H3ACRA"]);
    for key in ["hic15", "hic36", "peak_g"] {
        let (a, b) = (f(&xz, key), f(&lab, key));
        assert!(
            (a - b).abs() <= 1e-5 * b,
            "{key}: axes {a}, the lab's resultant {b}"
        );
    }
    // four channels, a channel twice, a resultant as an axis: refused
    for args in [
        vec![
            "--channel",
            "ax_g",
            "--channel",
            "ay_g",
            "--channel",
            "az_g",
            "--channel",
            "r_g",
        ],
        vec!["--channel", "ax_g", "--channel", "ax_g"],
    ] {
        let (code, _, err) = run(&[&["hic", p(&csv)], &args[..]].concat());
        assert_eq!(code, Some(2), "{args:?}: {err}");
    }
    let (code, _, err) = run(&[
        "hic",
        p(&ds),
        "--channel",
        "11HEAD0000H3ACXP",
        "--channel",
        "11HEAD0000H3ACRA",
    ]);
    assert_eq!(code, Some(2));
    assert!(err.contains("is a resultant"), "{err}");
}

#[test]
fn regress_help_texts_say_what_the_commands_take() {
    let help = |args: &[&str]| {
        let o = occupant().args(args).output().unwrap();
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let top = help(&["--help"]);
    assert!(
        top.contains("RK4 or DOP853") && top.contains("Rapier"),
        "{top}"
    );
    for cmd in ["compare", "hic"] {
        let h = help(&[cmd, "--help"]);
        assert!(h.contains("ISO-MME dataset"), "{cmd}: {h}");
    }
    // a dataset's output is a folder, not stdout
    let dir = tempfile::tempdir().unwrap();
    let ds = lab_fixtures::copy("LAB01", dir.path());
    let (code, out, err) = run(&[
        "filter",
        p(&ds),
        "--cfc",
        "1000",
        "--channel",
        "11HEAD0000H3ACXP",
        "-o",
        "-",
    ]);
    assert_eq!(code, Some(2));
    assert!(out.is_empty() && err.contains("give -o a folder"), "{err}");
    let filter = help(&["filter", "--help"]);
    assert!(!filter.contains("OUT.csv"), "{filter}");
    assert!(filter.contains("dataset's folder"), "{filter}");
}
