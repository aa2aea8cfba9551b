//! Evidence for the channels and figures a test reports (issue 23): the
//! chest's acceleration, the neck's force and moment, the head's excursion,
//! and the figures computed on them, checked against laws the formulas do
//! not use:
//! - Euler's law for the head about its CG: J_G3·θ̈3 = −(l3/2)·shear − M,
//!   with the shear and M the neck's, holds at every sample (the neck force
//!   comes from Newton's law for the head's CG, θ̈3 from the Lagrange
//!   equations: two routes to one motion);
//! - the chest's and the head CG's accelerations are the second
//!   differences of the positions the angles give (no acceleration used);
//! - at rest the neck carries the head's weight;
//! - the figures of plateaus worked by hand: chest a3ms (cumulative), the
//!   neck's maxima, Nij, the excursion.

use crate::common;

use common::{analytic_samples, engine_samples, paper_with, peak};
use occupant::history::{Channel, Sample, State, neck_axial_shear_n};
use occupant::injury::InjuryAccumulator;
use occupant::scenario::Scenario;
use std::path::Path;

const G: f64 = 9.80665;

fn damped_paper() -> Scenario {
    // the neck damped, so that the moment's damper term is exercised too
    let text = paper_with(
        "neck_stiffness_n_m_per_rad",
        "neck_stiffness_n_m_per_rad = 1000.0\nneck_damping_n_m_s_per_rad = 5.0",
    );
    Scenario::parse(&text, Path::new("damped.toml")).unwrap()
}

/// J_G3·θ̈3 + (l3/2)·shear + M, at a sample: 0 by Euler's law.
fn euler_residual(s: &Scenario, x: &Sample) -> f64 {
    let (m3, l3) = (s.occupant.head_mass_kg, s.occupant.head_length_m);
    let j = m3 * l3 * l3 / 12.0;
    j * x.accelerations.eps3_rad_per_s2
        + 0.5 * l3 * x.value(Channel::NeckShear)
        + x.value(Channel::NeckMoment)
}

/// The scale the residual is judged against: each term's largest size.
fn euler_scale(s: &Scenario, h: &[Sample]) -> f64 {
    let (m3, l3) = (s.occupant.head_mass_kg, s.occupant.head_length_m);
    let j = m3 * l3 * l3 / 12.0;
    (j * peak(h, Channel::Eps3))
        .max(0.5 * l3 * peak(h, Channel::NeckShear))
        .max(peak(h, Channel::NeckMoment))
}

#[test]
fn val_the_neck_force_and_moment_obey_eulers_law_for_the_head() {
    for s in [Scenario::built_in(), damped_paper()] {
        let h = analytic_samples(&s);
        let scale = euler_scale(&s, &h);
        let worst = h
            .iter()
            .map(|x| euler_residual(&s, x).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "analytic: worst Euler residual {worst:.3e} N·m, scale {scale:.3e} N·m (c23 {})",
            s.occupant.neck_damping_n_m_s_per_rad
        );
        // round-off of sums of terms of size `scale`
        assert!(worst <= 1e-9 * scale, "{worst:e} against {scale:e}");
        // the engine's accelerations are differences over its steps, and
        // its neck force and θ̈3 come from the same ones: measured 4.0e-6 of
        // the scale (paper, both dampings), bound at ten times that
        let h = engine_samples(&s);
        let worst = h
            .iter()
            .map(|x| euler_residual(&s, x).abs())
            .fold(0.0, f64::max);
        eprintln!("engine: worst Euler residual {worst:.3e} N·m");
        assert!(worst <= 4e-5 * scale, "{worst:e} against {scale:e}");
    }
}

/// Second central differences of a position sampled every `dt`.
fn second_difference(p: &[f64], dt: f64) -> Vec<f64> {
    p.windows(3)
        .map(|w| (w[0] - 2.0 * w[1] + w[2]) / (dt * dt))
        .collect()
}

#[test]
fn val_chest_and_neck_from_the_second_difference_of_the_positions() {
    let s = Scenario::built_in();
    let h = analytic_samples(&s);
    let dt = s.simulation.output_interval_s;
    let (l2, l3, m3) = (
        s.occupant.torso_length_m,
        s.occupant.head_length_m,
        s.occupant.head_mass_kg,
    );
    let pos = |f: &dyn Fn(&State) -> f64| h.iter().map(|x| f(&x.state)).collect::<Vec<_>>();
    let chest_x = pos(&|q| q.x1_m + 0.5 * l2 * q.theta2_rad.sin());
    let chest_y = pos(&|q| 0.5 * l2 * q.theta2_rad.cos());
    let head_x = pos(&|q| q.x1_m + l2 * q.theta2_rad.sin() + 0.5 * l3 * q.theta3_rad.sin());
    let head_y = pos(&|q| l2 * q.theta2_rad.cos() + 0.5 * l3 * q.theta3_rad.cos());
    // the difference's error is dt²/12 times the fourth derivative, about
    // (ω·dt)²/12 of the peak: 3.3e-5 for ω = 200 rad/s at dt = 1e-4 s
    // (measured 3.6e-6 to 1.1e-5)
    const REL: f64 = 5e-5;
    let inner = &h[1..h.len() - 1];
    let check = |fd: Vec<f64>, channel: Channel, to_channel: &dyn Fn(f64) -> f64| {
        let scale = peak(&h, channel);
        let worst = fd
            .iter()
            .zip(inner)
            .map(|(a, x)| (to_channel(*a) - x.value(channel)).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{}: worst |difference| {worst:.3e} against peak {scale:.3e}",
            channel.name()
        );
        assert!(worst <= REL * scale, "{}: {worst:e}", channel.name());
    };
    check(second_difference(&chest_x, dt), Channel::ChestAx, &|a| a);
    check(second_difference(&chest_y, dt), Channel::ChestAy, &|a| a);
    // no contact: the neck's force is m3·a_G3 + m3·g·ŷ
    check(second_difference(&head_x, dt), Channel::NeckFx, &|a| m3 * a);
    check(second_difference(&head_y, dt), Channel::NeckFy, &|a| {
        m3 * a + m3 * s.gravity_m_per_s2
    });
    // the excursion: the head CG's x relative to the car, from t = 0
    let x0 = head_x[0] - h[0].state.x1_m;
    for (x, hx) in h.iter().zip(&head_x) {
        let want = hx - x.state.x1_m - x0;
        assert!(
            (x.value(Channel::HeadExcursionX) - want).abs() <= 1e-12,
            "excursion at {}",
            x.t_s
        );
    }
    // the resultants
    for x in &h {
        let [cx, cy] = x.chest_accel_m_per_s2;
        assert_eq!(x.value(Channel::ChestAG), cx.hypot(cy) / G);
    }
}

/// The neck's axial and shear force a sample carries (computed once with
/// it, from the sine and cosine of θ3 its solver already had) are the
/// projection of its neck force on body 3 at its own θ3, by a fresh
/// `sin_cos`, to the bit: in both solvers, through the impact (the engine's
/// samples are Richardson's extrapolations), and under a pulse (the
/// analytic solver's x1 is the pulse's, θ3 its own).
#[test]
fn val_the_neck_projection_is_the_samples_own_theta3s() {
    let impact = Scenario::load(&repo("scenarios/paper_impact.toml")).unwrap();
    let pulse = Scenario::load(&repo("scenarios/sled_half_sine.toml")).unwrap();
    let mut checked = 0;
    for (name, h) in [
        ("analytic paper", analytic_samples(&Scenario::built_in())),
        ("analytic impact", analytic_samples(&impact)),
        ("analytic pulse", analytic_samples(&pulse)),
        ("engine paper", engine_samples(&Scenario::built_in())),
    ] {
        for x in &h {
            let (sin3, cos3) = x.state.theta3_rad.sin_cos();
            let [fx, fy] = x.neck_force_n;
            let want = [-(fx * sin3 + fy * cos3), fx * cos3 - fy * sin3];
            let got = [x.value(Channel::NeckAxial), x.value(Channel::NeckShear)];
            assert_eq!(
                got.map(f64::to_bits),
                want.map(f64::to_bits),
                "{name} at {} s: {got:?} vs {want:?}",
                x.t_s
            );
            checked += 1;
        }
    }
    assert!(checked > 3000, "only {checked} samples");
}

#[test]
fn val_at_rest_the_neck_carries_the_heads_weight() {
    let mut s = Scenario::built_in();
    s.vehicle.speed_m_per_s = 0.0;
    s.simulation.t_end_s = 0.01;
    let weight = s.occupant.head_mass_kg * s.gravity_m_per_s2;
    for x in analytic_samples(&s) {
        assert!(
            (x.value(Channel::NeckAxial) + weight).abs() < 1e-9,
            "compression m3·g"
        );
        assert!((x.value(Channel::NeckFy) - weight).abs() < 1e-9);
        for c in [
            Channel::NeckFx,
            Channel::NeckShear,
            Channel::NeckMoment,
            Channel::ChestAG,
            Channel::HeadExcursionX,
        ] {
            assert!(x.value(c).abs() < 1e-9, "{} = {}", c.name(), x.value(c));
        }
    }
}

/// A sample at `t` with the chest's acceleration along x, the neck's axial
/// force (the head upright: axial is −F_y, a push up is compression), its
/// moment and the excursion given.
fn sample(t: f64, chest_ax_g: f64, axial_n: f64, moment_n_m: f64, excursion_m: f64) -> Sample {
    Sample {
        t_s: t,
        chest_accel_m_per_s2: [chest_ax_g * G, 0.0],
        // upright head: axial = −F_y (tension pulls the head down)
        neck_force_n: [0.0, -axial_n],
        neck_axial_shear_n: neck_axial_shear_n([0.0, -axial_n], 0.0, 1.0),
        neck_moment_n_m: moment_n_m,
        head_excursion_x_m: excursion_m,
        ..Sample::default()
    }
}

#[test]
fn val_figures_of_smooth_pulses_worked_by_hand() {
    // 0.2 s at 10 kHz, pulses slow enough for the CFC filters to keep
    // their peaks (their content is far below the classes' corners):
    // - the chest: two half-sines of 40 g lasting 8 ms, far apart: above a
    //   level L a half-sine of peak P and length T stays T·(1 − 2·asin(L/P)/π),
    //   so the cumulative 3 ms level of both is 40·sin(π/2·(1 − 3/16)) =
    //   38.27 g, where one pulse alone (a continuous 3 ms) gives
    //   40·sin(π/2·(1 − 3/8)) = 33.26 g;
    // - the neck: a 40 ms half-sine of tension to 3403 N with flexion to
    //   155 N·m (Nij 0.5 + 0.5 = 1.0, NTF), then one of compression to
    //   3080 N with extension to 67.5 N·m (also 1.0, NCE);
    // - the excursion: 0.3·sin(πt/0.2 s), 0.3 m at 0.1 s.
    let half_sine = |t: f64, start: f64, length: f64| {
        let u = (t - start) / length;
        if (0.0..=1.0).contains(&u) {
            (std::f64::consts::PI * u).sin()
        } else {
            0.0
        }
    };
    let mut acc = InjuryAccumulator::default();
    for k in 0..=2000 {
        let t = k as f64 * 1e-4;
        let chest = 40.0 * (half_sine(t, 0.040, 0.008) + half_sine(t, 0.120, 0.008));
        let tension = half_sine(t, 0.050, 0.040);
        let compression = half_sine(t, 0.140, 0.040);
        let axial = 3403.0 * tension - 3080.0 * compression;
        let moment = 155.0 * tension - 67.5 * compression;
        let excursion = 0.3 * (std::f64::consts::PI * t / 0.2).sin();
        acc.push(&sample(t, chest, axial, moment, excursion));
    }
    let f = acc.figures(Vec::new(), Vec::new(), 0).unwrap();
    eprintln!(
        "chest a3ms {} g, peak {} g; tension {} N, compression {} N, flexion {} N·m, extension {} N·m; Nij {} {} at {} s; excursion {} m",
        f.chest_a3ms_g,
        f.chest_peak_g,
        f.neck_tension_max_n,
        f.neck_compression_max_n,
        f.neck_moment_flexion_max_n_m,
        f.neck_moment_extension_max_n_m,
        f.nij,
        f.nij_mode,
        f.nij_t_s,
        f.head_excursion_max_m
    );
    // within 1 %: the filters' attenuation at these frequencies and the
    // 0.1 ms resolution of the cumulative count
    let within = |got: f64, want: f64, what: &str| {
        assert!((got / want - 1.0).abs() < 0.01, "{what}: {got} vs {want}");
    };
    within(
        f.chest_a3ms_g,
        38.27,
        "chest a3ms, cumulative over both pulses",
    );
    within(f.chest_peak_g, 40.0, "chest peak");
    within(f.neck_tension_max_n, 3403.0, "tension");
    within(f.neck_compression_max_n, 3080.0, "compression");
    within(f.neck_moment_flexion_max_n_m, 155.0, "flexion");
    within(f.neck_moment_extension_max_n_m, 67.5, "extension");
    within(f.nij, 1.0, "Nij");
    assert!(["NTF", "NCE"].contains(&f.nij_mode), "{}", f.nij_mode);
    within(f.head_excursion_max_m, 0.3, "excursion");
    // the table: every criterion, each against its limit
    let names: Vec<&str> = f.fmvss208.iter().map(|c| c.criterion).collect();
    assert_eq!(
        names,
        [
            "HIC15",
            "HIC36",
            "chest a3ms",
            "neck tension",
            "neck compression",
            "Nij"
        ]
    );
    let limits: Vec<f64> = f.fmvss208.iter().map(|c| c.limit).collect();
    assert_eq!(limits, [700.0, 1000.0, 60.0, 4170.0, 4000.0, 1.0]);
    for c in &f.fmvss208 {
        assert_eq!(c.within_limit, c.value <= c.limit, "{}", c.criterion);
    }
}

fn occupant() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("occupant").expect("binary is built")
}

fn repo(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The FMVSS 208 table is in run's output, summary.json, the check report
/// and the sweep's runs.csv and report, each criterion against its limit as
/// "within" or "exceeds", apart from the solvers' agreement verdict: no
/// "pass" stands on a criterion's line, no "(limit 700)" beside a
/// difference.
#[test]
fn regress_the_fmvss208_table_stands_apart_from_the_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let run = occupant()
        .args(["run", repo("scenarios/paper_impact.toml").to_str().unwrap()])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(run.status.success(), "{run:?}");
    let stdout = String::from_utf8(run.stdout).unwrap();
    let table: Vec<&str> = stdout
        .lines()
        .skip_while(|l| !l.starts_with("FMVSS 208 criteria"))
        .take(8)
        .collect();
    assert!(table[0].contains("not the solvers' agreement"), "{stdout}");
    for (line, name) in table[2..].iter().zip(occupant::injury::body::CRITERIA) {
        assert!(line.starts_with(name), "{line}");
        assert!(
            line.contains("exceeds") || line.contains("within"),
            "{line}"
        );
        assert!(!line.contains("pass"), "{line}");
    }
    let summary = json(&out.join("paper_impact/summary.json"));
    for solver in ["analytic", "engine"] {
        let i = &summary[solver]["injury"];
        let rows = i["fmvss208"].as_array().unwrap();
        let value = |k: &str| i[k].as_f64().unwrap();
        let expected = [
            value("hic15"),
            value("hic36"),
            value("chest_a3ms_g"),
            value("neck_tension_max_n"),
            value("neck_compression_max_n"),
            value("nij"),
        ];
        let mut all = true;
        for (row, want) in rows.iter().zip(expected) {
            assert_eq!(row["value"].as_f64().unwrap(), want, "{row}");
            let within = row["value"].as_f64() <= row["limit"].as_f64();
            assert_eq!(row["within_limit"].as_bool(), Some(within), "{row}");
            all &= within;
        }
        assert_eq!(rows.len(), 6);
        assert_eq!(i["within_fmvss208"].as_bool(), Some(all));
        // the figures are in the summary, with the intercepts used
        for key in [
            "neck_moment_flexion_max_n_m",
            "neck_moment_extension_max_n_m",
            "head_excursion_max_m",
            "nij_t_s",
        ] {
            assert!(i[key].is_number(), "{solver}: {key}");
        }
        assert_eq!(i["nij_intercepts"]["tension_n"], 6806.0);
        assert_eq!(i["nij_intercepts"]["extension_n_m"], 135.0);
    }

    // check: the table after the verdict, under the note that says so
    let scenarios = dir.path().join("in");
    std::fs::create_dir_all(&scenarios).unwrap();
    std::fs::copy(
        repo("scenarios/paper_impact.toml"),
        scenarios.join("paper_impact.toml"),
    )
    .unwrap();
    let checked = dir.path().join("c");
    let check = occupant()
        .args(["check", scenarios.to_str().unwrap()])
        .args(["--out", checked.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(check.status.code(), Some(0), "{check:?}");
    let md = std::fs::read_to_string(checked.join("report.md")).unwrap();
    assert!(!md.contains("(limit 700)"), "no limit beside a difference");
    assert!(md.contains("Not judged by the verdict above"), "{md}");
    let row = md
        .lines()
        .find(|l| l.starts_with("| HIC15 | 700 |"))
        .unwrap_or_else(|| panic!("a HIC15 row against 700: {md}"));
    assert!(row.contains("exceeds") && !row.contains("pass"), "{row}");

    // a sweep: the figures and the exceeded criteria per run, equal to a
    // run's summary; the report's table
    let sweep = dir.path().join("sweep.toml");
    std::fs::write(
        &sweep,
        format!(
            "name = \"one\"\nbase = {:?}\n[[parameter]]\nkey = \"occupant.neck_stiffness_n_m_per_rad\"\nvalues = [200.0]\n",
            repo("scenarios/paper_impact.toml").to_str().unwrap()
        ),
    )
    .unwrap();
    let swept = dir.path().join("s");
    let result = occupant()
        .args(["sweep", sweep.to_str().unwrap()])
        .args(["--out", swept.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(result.status.success(), "{result:?}");
    let mut reader = csv::Reader::from_path(swept.join("one/runs.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let record = reader.records().next().unwrap().unwrap();
    let cell = |name: &str| {
        let i = header.iter().position(|h| h == name).unwrap();
        record[i].to_owned()
    };
    let a = &summary["analytic"]["injury"];
    for key in [
        "chest_a3ms_g",
        "chest_peak_g",
        "neck_tension_max_n",
        "neck_compression_max_n",
        "neck_moment_flexion_max_n_m",
        "neck_moment_extension_max_n_m",
        "nij",
        "head_excursion_max_m",
    ] {
        let got: f64 = cell(key).parse().unwrap();
        assert_eq!(got, a[key].as_f64().unwrap(), "runs.csv {key}");
    }
    let exceeded: Vec<String> = a["fmvss208"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["within_limit"] == false)
        .map(|r| r["criterion"].as_str().unwrap().to_owned())
        .collect();
    assert_eq!(cell("fmvss208_exceeded"), exceeded.join(";"));
    let report = std::fs::read_to_string(swept.join("one/report.html")).unwrap();
    assert!(report.contains("FMVSS 208 criteria"), "sweep report");
    assert!(report.contains("runs exceeding"), "sweep report");
}

/// Every new channel is exported to the ISO-MME dataset under its code,
/// equal to the CSV's column, and the filtered ones give the summary's
/// figures back through `occupant hic`.
#[test]
fn val_the_iso_mme_export_holds_the_chest_and_neck_channels() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let run = occupant()
        .args(["run", repo("scenarios/paper_impact.toml").to_str().unwrap()])
        .args(["--out", out.to_str().unwrap(), "--iso-mme"])
        .output()
        .unwrap();
    assert!(run.status.success(), "{run:?}");
    let folder = out.join("paper_impact");
    let summary = json(&folder.join("summary.json"));
    for solver in ["analytic", "engine"] {
        let csv = occupant::io::read_csv(&folder.join(format!("{solver}.csv"))).unwrap();
        let ds = folder.join("iso-mme").join(solver);
        let set = occupant::io::iso_mme::read_dataset(&ds, &[]).unwrap();
        let col = |n: &str| csv.column(n).unwrap().to_vec();
        for (code, expected, scale) in [
            ("11CHST000000ACX0", col("chest_ax_m_per_s2"), 1.0),
            ("11CHST000000ACZ0", col("chest_ay_m_per_s2"), -1.0),
            ("11CHST000000ACR0", col("chest_a_g"), G),
            ("11NECKLO0000FOX0", col("neck_shear_n"), 1.0),
            ("11NECKLO0000FOZ0", col("neck_axial_n"), 1.0),
            ("11NECKLO0000MOY0", col("neck_moment_n_m"), 1.0),
            ("11HEAD000000DSX0", col("head_excursion_x_m"), 1.0),
        ] {
            // the reader gives SI: m/s², N, N·m, m
            let got = set
                .column(code)
                .unwrap_or_else(|e| panic!("{solver}: {code}: {e}"));
            let peak = expected
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
                .max(1e-300);
            for (g, e) in got.iter().zip(&expected) {
                assert!(
                    (g - scale * e).abs() <= 1e-12 * peak * scale.abs(),
                    "{solver} {code}: {g} vs {}",
                    scale * e
                );
            }
        }
        // the filtered chest resultant's cumulative 3 ms is the summary's
        let hic = occupant()
            .args(["hic", ds.to_str().unwrap(), "--channel", "11CHST000000ACRC"])
            .args(["--cfc", "none", "--json"])
            .output()
            .unwrap();
        assert!(hic.status.success(), "{hic:?}");
        let h: serde_json::Value = serde_json::from_slice(&hic.stdout).unwrap();
        let want = summary[solver]["injury"]["chest_a3ms_g"].as_f64().unwrap();
        let got = h["a3ms_g"].as_f64().unwrap();
        assert!((got / want - 1.0).abs() < 1e-9, "{solver}: {got} vs {want}");
        for code in ["11NECKLO0000FOZB", "11NECKLO0000MOYB", "11NECKLO0000FOXB"] {
            assert!(set.column(code).is_ok(), "{solver}: {code}");
        }
        // the largest filtered tension is the summary's
        let fz = set.column("11NECKLO0000FOZB").unwrap();
        let tension = fz.iter().fold(0.0f64, |m, v| m.max(*v));
        let want = summary[solver]["injury"]["neck_tension_max_n"]
            .as_f64()
            .unwrap();
        assert!(
            (tension / want - 1.0).abs() < 1e-9,
            "{solver}: {tension} vs {want}"
        );
    }
}

/// `scenarios/sled_damped.toml` is `sled_half_sine.toml` with dampers of
/// the damping ratio its comment states (0.3 on each joint's own mode),
/// and shows what the docs say: a later, slower hit on the panel, a lower
/// HIC15 whose window is within the contact in both.
#[test]
fn val_the_damped_sled_scenario_is_what_its_comment_says() {
    let load = |name: &str| {
        let path = repo(&format!("scenarios/{name}.toml"));
        Scenario::parse(&std::fs::read_to_string(&path).unwrap(), &path).unwrap()
    };
    let (plain, damped) = (load("sled_half_sine"), load("sled_damped"));
    let o = &damped.occupant;
    let zeta = |c: f64, k: f64, inertia: f64| c / (2.0 * (k * inertia).sqrt());
    let neck = zeta(
        o.neck_damping_n_m_s_per_rad,
        o.neck_stiffness_n_m_per_rad,
        o.head_mass_kg * o.head_length_m * o.head_length_m / 3.0,
    );
    let hip = zeta(
        o.hip_damping_n_m_s_per_rad,
        o.hip_stiffness_n_m_per_rad,
        o.torso_mass_kg * o.torso_length_m * o.torso_length_m / 3.0,
    );
    assert!(
        (neck - 0.3).abs() < 0.005 && (hip - 0.3).abs() < 0.005,
        "{neck} {hip}"
    );
    let run = |s: &Scenario| {
        occupant::simulate::solve(s, occupant::solver::SolverKind::Analytic).unwrap()
    };
    let (a, b) = (run(&plain), run(&damped));
    let (ca, cb) = (a.contact.unwrap(), b.contact.unwrap());
    let (ia, ib) = (a.injury.unwrap(), b.injury.unwrap());
    eprintln!(
        "contact {} → {} s, closing {} → {} m/s, HIC15 {} → {}, tension {} → {} N, Nij {} → {}",
        ca.t_s,
        cb.t_s,
        ca.closing_speed_m_per_s,
        cb.closing_speed_m_per_s,
        ia.head.hic15,
        ib.head.hic15,
        ia.neck_tension_max_n,
        ib.neck_tension_max_n,
        ia.nij,
        ib.nij
    );
    assert!(cb.t_s > ca.t_s && cb.closing_speed_m_per_s < ca.closing_speed_m_per_s);
    assert!(ib.head.hic15 < 0.6 * ia.head.hic15);
    assert!(ia.hic15_during_contact && ib.hic15_during_contact);
    assert!(ib.neck_tension_max_n < ia.neck_tension_max_n);
}

/// `compare` judges the neck force's components as `check` does: against
/// the largest reference peak of the four, so the two commands give one
/// error for `neck_shear_n` on the same histories (it failed `compare` at
/// its own peak where `check` passed).
#[test]
fn regress_compare_judges_the_neck_shear_as_check_does() {
    let dir = tempfile::tempdir().unwrap();
    let scenarios = dir.path().join("in");
    std::fs::create_dir_all(&scenarios).unwrap();
    std::fs::copy(
        repo("scenarios/soft_panel.toml"),
        scenarios.join("soft_panel.toml"),
    )
    .unwrap();
    let checked = dir.path().join("c");
    let check = occupant()
        .args(["check", scenarios.to_str().unwrap()])
        .args(["--out", checked.to_str().unwrap()])
        .env_remove("GITHUB_STEP_SUMMARY")
        .output()
        .unwrap();
    assert_eq!(check.status.code(), Some(0), "{check:?}");
    let error_of = |summary: &serde_json::Value| {
        summary["cases"][0]["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["channel"] == "neck_shear_n")
            .map(|c| c["error"].as_f64().unwrap())
            .unwrap()
    };
    let in_check = error_of(&json(&checked.join("summary.json")));
    let case = checked.join("soft_panel");
    let compared = dir.path().join("m");
    let cmp = occupant()
        .arg("compare")
        .args([
            case.join("analytic.csv").to_str().unwrap(),
            case.join("engine.csv").to_str().unwrap(),
        ])
        .args([
            "--channel",
            "neck_shear_n",
            "--out",
            compared.to_str().unwrap(),
        ])
        .env_remove("GITHUB_STEP_SUMMARY")
        .output()
        .unwrap();
    assert_eq!(cmp.status.code(), Some(0), "{cmp:?}");
    let in_compare = error_of(&json(&compared.join("summary.json")));
    assert!(
        (in_compare / in_check - 1.0).abs() < 1e-9,
        "compare {in_compare} vs check {in_check}"
    );
}
