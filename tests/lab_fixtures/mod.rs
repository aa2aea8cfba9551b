//! The generator of the lab-style ISO-MME datasets in `tests/fixtures/lab/`:
//! datasets written the way test laboratories write them, not the way our
//! own export does, for the reader's tests (issue 21).
//!
//! Regenerate with
//! `cargo test --release --locked --test main iso_mme::regenerate_lab_fixtures -- --ignored`;
//! `regress_lab_fixtures_are_what_the_generator_writes` checks the
//! committed files are its output, byte for byte.
//!
//! `LAB01` (one file per way of writing):
//! - `LAB01.mme`: UTF-8 with a byte-order mark, CRLF, names padded with
//!   spaces to column 29, empty and `NOVALUE` values, a `ö` in a name;
//! - `Channel/LAB01.chn`: CRLF, names padded with tabs;
//! - `.001` `11TIRS000000TIRP`: the explicit time channel, s, CRLF,
//!   decimal times (`-0.000500`, …);
//! - `.002` `11HEAD0000H3ACXP`: head X, unfiltered (P), g, explicit time
//!   (`Reference channel :explicit`), CRLF, 4 decimals;
//! - `.003` `11CHST0000H3DSXC`: chest deflection, CFC 180, `µm`, in
//!   windows-1252 (its name holds `ü` and `µ`), implicit time
//!   (−0.5 ms + k·0.1 ms), tab padding, values as `1.234560E+03`;
//! - `.004` `11HEAD0000H3ACZP`: head Z, unfiltered, g, UTF-8 with a BOM, LF,
//!   implicit time, 4 decimals;
//! - `.005` `11HEAD0000H3ACRA`: the resultant of `.002` and `.004`, each
//!   filtered at CFC 1000 first (by the library's J211 filter), class
//!   1000, implicit time, 6 decimals;
//! - `.006` `11NECKUP00H3FOXB`: neck force, kN, CFC 600, with `NOVALUE`
//!   samples (a dropped channel);
//! - `.007` `11HEAD0000H3ACYC`: head Y at CFC 180, g.
//!
//! The head's resultant is a half-sine of 80 g over 30 ms from t = 5 ms,
//! along a fixed direction (X 0.8, Z 0.6 of it), sampled at 10 kHz from
//! −0.5 ms, 601 samples: its HIC36 is 0.4146·80^2.5·0.030 = 712.1 (Chou &
//! Nyquist), before filtering.
//!
//! `LAB02`: `LAB01`'s channels `.001`–`.005` as the same lab writes them,
//! the head's channels 1 g higher throughout (every other value equal).
#![allow(dead_code)]

use occupant::injury::cfc::{Cfc, filter};
use std::path::{Path, PathBuf};

/// Samples of every channel.
pub const N: usize = 601;
/// The first sample's time \[s\] and the interval \[s\].
pub const T0_S: f64 = -0.0005;
pub const DT_S: f64 = 1e-4;
/// The half-sine's peak \[g\], duration and start \[s\].
pub const PEAK_G: f64 = 80.0;
pub const PULSE_S: f64 = 0.030;
pub const START_S: f64 = 0.005;
/// The head's direction: X and Z parts of the resultant.
pub const X_PART: f64 = 0.8;
pub const Z_PART: f64 = 0.6;

/// The folder of the committed fixtures.
pub fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/lab")
}

/// The resultant half-sine at sample k \[g\].
pub fn half_sine(k: usize) -> f64 {
    let t = T0_S + k as f64 * DT_S;
    let u = (t - START_S) / PULSE_S;
    if (0.0..=1.0).contains(&u) {
        PEAK_G * (std::f64::consts::PI * u).sin()
    } else {
        0.0
    }
}

/// `v` windows-1252-encoded (the characters used here only).
fn cp1252(text: &str) -> Vec<u8> {
    text.chars()
        .map(|c| match c as u32 {
            u @ 0..=0x7F | u @ 0xA0..=0xFF => u as u8,
            _ => panic!("{c:?} is not in the fixtures' windows-1252 subset"),
        })
        .collect()
}

/// Header lines, the name padded to column 29 with spaces.
fn padded(lines: &[(&str, String)], eol: &str) -> String {
    lines
        .iter()
        .map(|(n, v)| format!("{n:<28}:{v}{eol}"))
        .collect()
}

/// Header lines, the name followed by tabs to column 33 (tab stops of 8).
fn tabbed(lines: &[(&str, String)], eol: &str) -> String {
    lines
        .iter()
        .map(|(n, v)| {
            let tabs = (32usize.saturating_sub(n.len())).div_ceil(8).max(1);
            format!("{n}{}:{v}{eol}", "\t".repeat(tabs))
        })
        .collect()
}

struct Spec<'a> {
    name: &'a str,
    code: &'a str,
    unit: &'a str,
    class: &'a str,
    explicit: bool,
}

fn channel_header(s: &Spec) -> Vec<(&'static str, String)> {
    let mut h = vec![
        ("Name of the channel", s.name.to_owned()),
        ("Laboratory channel code", "NOVALUE".to_owned()),
        ("Customer channel code", String::new()),
        ("Channel code", s.code.to_owned()),
        ("Name of the dimension", s.code[12..14].to_owned()),
        ("Direction", s.code[14..15].to_owned()),
        ("Channel frequency class", s.class.to_owned()),
        ("Unit", s.unit.to_owned()),
        ("Reference system", "SAE J211".to_owned()),
        ("Transducer type", "NOVALUE".to_owned()),
        ("Pre-filter type", String::new()),
    ];
    if s.explicit {
        h.push(("Reference channel", "explicit".to_owned()));
        h.push(("Reference channel name", "11TIRS000000TIRP".to_owned()));
    } else {
        h.push(("Time of first sample", format!("{T0_S}")));
        h.push(("Sampling interval", format!("{DT_S}")));
        h.push(("Reference channel", "implicit".to_owned()));
    }
    h.push(("Number of samples", N.to_string()));
    h.push(("Data source", "Lab measurement".to_owned()));
    h
}

/// The files of `LAB01` (`offset_g` 0) or `LAB02` (the head 1 g higher,
/// channels `.001`–`.005` only), as (path in the dataset, bytes).
fn dataset(stem: &str, offset_g: f64, all: bool) -> Vec<(PathBuf, Vec<u8>)> {
    let crlf = "\r\n";
    let mut files = Vec::new();
    // the test header: BOM, CRLF, spaces
    let mut mme = b"\xEF\xBB\xBF".to_vec();
    mme.extend(
        padded(
            &[
                ("Data format edition number", "1.6".into()),
                ("Laboratory name", "Crash Lab Göteborg".into()),
                ("Laboratory contact name", "NOVALUE".into()),
                ("Customer name", String::new()),
                ("Title", format!("Sled test {stem}")),
                ("Timestamp", "2026-11-30 14:05:00".into()),
                ("Number of test objects", "1".into()),
                ("Comments", String::new()),
            ],
            crlf,
        )
        .into_bytes(),
    );
    files.push((PathBuf::from(format!("{stem}.mme")), mme));
    let mut list = vec![
        ("11TIRS000000TIRP", "Time"),
        ("11HEAD0000H3ACXP", "Head acceleration X"),
        ("11CHST0000H3DSXC", "Chest deflection X"),
        ("11HEAD0000H3ACZP", "Head acceleration Z"),
        ("11HEAD0000H3ACRA", "Head acceleration resultant CFC 1000"),
    ];
    if all {
        list.push(("11NECKUP00H3FOXB", "Neck force X"));
        list.push(("11HEAD0000H3ACYC", "Head acceleration Y CFC 180"));
    }
    let mut chn = vec![
        ("Instrumentation standard", "SAE J211".to_owned()),
        ("Number of channels", list.len().to_string()),
    ];
    let names: Vec<String> = (1..=list.len())
        .map(|i| format!("Name of channel {i:03}"))
        .collect();
    for (name, (code, label)) in names.iter().zip(&list) {
        chn.push((name.as_str(), format!("{code} / {label}")));
    }
    let channel = |i: usize| PathBuf::from(format!("Channel/{stem}.{i:03}"));
    files.push((
        PathBuf::from(format!("Channel/{stem}.chn")),
        tabbed(&chn, crlf).into_bytes(),
    ));
    // .001: the explicit time channel
    let mut t = padded(
        &channel_header(&Spec {
            name: "Time",
            code: "11TIRS000000TIRP",
            unit: "s",
            class: "NOVALUE",
            explicit: false,
        }),
        crlf,
    );
    for k in 0..N {
        t.push_str(&format!("{:.6}{crlf}", T0_S + k as f64 * DT_S));
    }
    files.push((channel(1), t.into_bytes()));
    let head = |part: f64, k: usize| part * half_sine(k) + offset_g;
    // .002: head X, explicit time, CRLF, 4 decimals
    let mut x = padded(
        &channel_header(&Spec {
            name: "Head acceleration X",
            code: "11HEAD0000H3ACXP",
            unit: "g",
            class: "NOVALUE",
            explicit: true,
        }),
        crlf,
    );
    for k in 0..N {
        x.push_str(&format!("{:.4}{crlf}", head(X_PART, k)));
    }
    files.push((channel(2), x.into_bytes()));
    // .003: chest, windows-1252, µm, tabs, exponent style
    let mut c = tabbed(
        &channel_header(&Spec {
            name: "Brustkorb Eindrückung X (µm)",
            code: "11CHST0000H3DSXC",
            unit: "µm",
            class: "180",
            explicit: false,
        }),
        crlf,
    );
    for k in 0..N {
        let v = 30_000.0 * (k as f64 / (N - 1) as f64 * std::f64::consts::PI).sin();
        let text = format!("{v:.6E}");
        // `1.234560E3` → `1.234560E+03`
        let (m, e) = text.split_once('E').unwrap();
        let e: i32 = e.parse().unwrap();
        let sign = if e < 0 { '-' } else { '+' };
        c.push_str(&format!("{m}E{sign}{:02}{crlf}", e.abs()));
    }
    files.push((channel(3), cp1252(&c)));
    // .004: head Z, BOM, LF
    let mut z = "\u{FEFF}".to_owned();
    z.push_str(&padded(
        &channel_header(&Spec {
            name: "Head acceleration Z",
            code: "11HEAD0000H3ACZP",
            unit: "g",
            class: "0",
            explicit: false,
        }),
        "\n",
    ));
    for k in 0..N {
        z.push_str(&format!("{:.4}\n", head(Z_PART, k)));
    }
    files.push((channel(4), z.into_bytes()));
    // .005: the resultant of the filtered axes, as written
    let axis = |part: f64| -> Vec<f64> {
        let written: Vec<f64> = (0..N)
            .map(|k| format!("{:.4}", head(part, k)).parse().unwrap())
            .collect();
        filter(Cfc::Cfc1000, DT_S, &written)
    };
    let (fx, fz) = (axis(X_PART), axis(Z_PART));
    let mut r = padded(
        &channel_header(&Spec {
            name: "Head acceleration resultant CFC 1000",
            code: "11HEAD0000H3ACRA",
            unit: "g",
            class: "1000",
            explicit: false,
        }),
        crlf,
    );
    for k in 0..N {
        r.push_str(&format!("{:.6}{crlf}", fx[k].hypot(fz[k])));
    }
    files.push((channel(5), r.into_bytes()));
    if all {
        // .006: neck force with dropped samples
        let mut f = padded(
            &channel_header(&Spec {
                name: "Neck force X",
                code: "11NECKUP00H3FOXB",
                unit: "kN",
                class: "600",
                explicit: false,
            }),
            crlf,
        );
        for k in 0..N {
            if (200..210).contains(&k) {
                f.push_str(&format!("NOVALUE{crlf}"));
            } else {
                f.push_str(&format!("{:.3}{crlf}", 0.01 * half_sine(k)));
            }
        }
        files.push((channel(6), f.into_bytes()));
        // .007: head Y, already at CFC 180
        let mut y = padded(
            &channel_header(&Spec {
                name: "Head acceleration Y CFC 180",
                code: "11HEAD0000H3ACYC",
                unit: "g",
                class: "180",
                explicit: false,
            }),
            crlf,
        );
        for k in 0..N {
            y.push_str(&format!("{:.4}{crlf}", 0.05 * half_sine(k)));
        }
        files.push((channel(7), y.into_bytes()));
    }
    files
}

/// Every fixture, as (path under `tests/fixtures/lab/`, bytes).
pub fn all_files() -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    for (stem, offset, all) in [("LAB01", 0.0, true), ("LAB02", 1.0, false)] {
        for (p, b) in dataset(stem, offset, all) {
            files.push((Path::new(stem).join(p), b));
        }
    }
    files
}

/// A copy of the fixture dataset `stem` in `dir`: its folder.
pub fn copy(stem: &str, dir: &Path) -> PathBuf {
    let to = dir.join(stem);
    for (p, bytes) in all_files() {
        if let Ok(rest) = p.strip_prefix(stem) {
            let target = to.join(rest);
            std::fs::create_dir_all(target.parent().unwrap()).unwrap();
            let committed = std::fs::read(fixtures().join(&p)).unwrap_or(bytes);
            std::fs::write(target, committed).unwrap();
        }
    }
    to
}
