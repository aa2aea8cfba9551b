//! A run's ISO-MME dataset: the channels of one solver's history, named by
//! ISO codes, signed and oriented as SAE J211 asks (+X forward, +Z down;
//! the model's y is up, so z = −y; rotations right-handed about +Y, the
//! occupant's right, so the model's forward angles θ change sign).
//!
//! | code | channel | unit |
//! |---|---|---|
//! | `11HEAD000000ACX0` | head-centre acceleration along X, unfiltered | g |
//! | `11HEAD000000ACZ0` | head-centre acceleration along Z (−y), unfiltered | g |
//! | `11HEAD000000ACR0` | its resultant, unfiltered (our `head_a_g`) | g |
//! | `11HEAD000000ACXA` | X, resampled to 10 kHz and CFC 1000-filtered, as the HIC | g |
//! | `11HEAD000000ACZA` | Z, likewise | g |
//! | `11HEAD000000ACRA` | resultant of the two filtered axes: what the HIC is computed on | g |
//! | `10VEHC0000CGACX0` | body 1's (the car's) acceleration a1 | m/s**2 |
//! | `10VEHC0000CGVEX0` | body 1's velocity v1 | m/s |
//! | `10VEHC0000CGDSX0` | body 1's displacement x1 | m |
//! | `11CHST000000ANY0` | torso angle about +Y: −θ2 | rad |
//! | `11CHST000000AVY0` | torso angular velocity: −ω2 | rad/s |
//! | `11CHST000000AAY0` | torso angular acceleration: −ε2 | rad/s**2 |
//! | `11HEAD000000ANY0` | neck/head angle about +Y: −θ3 | rad |
//! | `11HEAD000000AVY0` | neck/head angular velocity: −ω3 | rad/s |
//! | `11HEAD000000AAY0` | neck/head angular acceleration: −ε3 | rad/s**2 |
//! | `10DASB000000FOR0` | head-to-panel contact force, magnitude (on the panel: `DASB`, dashboard, of the vehicle) | N |
//! | `10DASB000000DSR0` | the head's penetration into the panel (the dashboard's local deformation) | m |
//! | `11CHST000000ACX0`, `…ACZ0`, `…ACR0` | the torso CG's (the chest's) acceleration X, Z (−y) and resultant, unfiltered | g |
//! | `11CHST000000ACXC`, `…ACZC`, `…ACRC` | the same axes resampled to 10 kHz and CFC 180-filtered, and their resultant: what chest a3ms is computed on | g |
//! | `11NECKLO0000FOX0` | the neck hinge's shear force (`neck_shear_n`) | N |
//! | `11NECKLO0000FOZ0` | its axial force, tension positive (`neck_axial_n`) | N |
//! | `11NECKLO0000MOY0` | its moment, flexion positive (`neck_moment_n_m`) | N*m |
//! | `11NECKLO0000FOXB`, `…FOZB`, `…MOYB` | the same, resampled to 10 kHz and CFC 600-filtered: what the neck figures and Nij are computed on | N, N*m |
//! | `11HEAD000000DSX0` | the head CG's excursion X relative to the car (`head_excursion_x_m`) | m |
//!
//! Every channel but the filtered ones is sampled at the output interval
//! from the first sample; the filtered ones on the 10 kHz grid the figures
//! in `summary.json` use. The neck's channels are of the model's hinge at
//! the torso's top (`NECKLO`, the lower neck), not of an upper-neck load
//! cell; their signs are the figures' (tension, flexion positive), as
//! pyisomme's Nij reads them.

use crate::history::{Channel, Sample, Unit};
use crate::injury::InjuryAccumulator;
use crate::injury::hic::G;
use crate::io::iso_mme::{Header, MmeChannel, MmeTest};
use crate::scenario::{Scenario, ScenarioError};

/// The most samples a channel of the export may hold, judged before the
/// run: 50 s at the 10 kHz of the filtered head channels (a crash lasts
/// about 0.1 s). About 12 MB of text per channel, 30 channels.
pub const MAX_EXPORT_SAMPLES: u64 = 500_000;

/// Refuses, before anything runs, a scenario whose export would exceed
/// [`MAX_EXPORT_SAMPLES`] in a channel: the filtered head channels on the
/// 10 kHz grid over `t_end_s`, the others at `output_interval_s`. Before:
/// `t_end_s = 9999` wrote 1e8 samples a channel, and held them, until the
/// process was killed at 7.6 GB.
pub fn check_export_size(scenario: &Scenario) -> Result<(), ScenarioError> {
    let sim = &scenario.simulation;
    let at_output = (sim.t_end_s / sim.output_interval_s + 1e-9).floor() + 1.0;
    let at_10khz = (sim.t_end_s / 1e-4 + 1e-9).floor() + 1.0;
    let (samples, key, grid) = if at_10khz >= at_output {
        (
            at_10khz,
            "simulation.t_end_s",
            "the CFC 1000 head channels, on the 10 kHz grid over t_end_s",
        )
    } else {
        (
            at_output,
            "simulation.output_interval_s",
            "the channels sampled at output_interval_s over t_end_s",
        )
    };
    if samples <= MAX_EXPORT_SAMPLES as f64 {
        return Ok(());
    }
    let value = if key == "simulation.t_end_s" {
        sim.t_end_s
    } else {
        sim.output_interval_s
    };
    Err(ScenarioError::Invalid {
        file: scenario.file.clone(),
        key: key.to_owned(),
        value: crate::scenario::number(value),
        rule: format!(
            "with --iso-mme the export would hold {samples:.3e} samples in a channel ({grid}; t_end_s = {}, output_interval_s = {}), more than the {MAX_EXPORT_SAMPLES} allowed (about {:.0} MB of text a channel): shorten simulation.t_end_s, raise simulation.output_interval_s, or run without --iso-mme",
            crate::scenario::number(sim.t_end_s),
            crate::scenario::number(sim.output_interval_s),
            samples * 24.0 / 1e6
        ),
    })
}

/// What a dataset's test header says of the run.
pub struct RunInfo<'a> {
    /// The scenario's `name`.
    pub scenario: &'a str,
    /// The scenario file as given.
    pub source: &'a str,
    /// The solver's name (`analytic` or `engine`).
    pub solver: &'a str,
    /// The sampling interval of the histories \[s\].
    pub output_interval_s: f64,
}

/// A text for a header line: every control character (a newline, a
/// carriage return, a tab, an escape, …) written as a visible escape
/// (`\n`, `\u{1b}`), so that no text from outside (the scenario file's
/// path) can end its line and start another: a header line is one
/// `name :value` line, whatever the value.
pub fn header_value(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// The samples on the uniform grid t0 + k·dt (a last sample at a t_end off
/// the grid is left out: a dataset's time axis is implicit).
fn uniform(history: &[Sample], dt: f64) -> Vec<&Sample> {
    let Some(t0) = history.first().map(|s| s.t_s) else {
        return Vec::new();
    };
    let mut kept = Vec::with_capacity(history.len());
    for s in history {
        let expected = t0 + kept.len() as f64 * dt;
        if (s.t_s - expected).abs() <= 1e-6 * dt {
            kept.push(s);
        }
    }
    kept
}

/// The dataset of one solver's run.
pub fn run_dataset(info: &RunInfo<'_>, history: &[Sample], injury: &InjuryAccumulator) -> MmeTest {
    let head = &injury.filtered_axes();
    let body = &injury.filtered_body();
    let dt = info.output_interval_s;
    let samples = uniform(history, dt);
    let t0 = samples.first().map_or(0.0, |s| s.t_s);
    let raw = |code: &str, name: &str, unit: Unit, f: &dyn Fn(&Sample) -> f64| MmeChannel {
        code: code.to_owned(),
        name: name.to_owned(),
        unit,
        cfc: "0",
        t0_s: t0,
        dt_s: dt,
        values: samples.iter().map(|s| f(s)).collect(),
    };
    let filtered_as = |code: &str, name: &str, unit: Unit, cfc: &'static str, values| MmeChannel {
        code: code.to_owned(),
        name: name.to_owned(),
        unit,
        cfc,
        t0_s: head.times.first().copied().unwrap_or(0.0),
        dt_s: 1e-4,
        values,
    };
    let filtered =
        |code: &str, name: &str, values: Vec<f64>| filtered_as(code, name, Unit::G, "1000", values);
    let ch = |c: Channel| move |s: &Sample| s.value(c);
    let neg = |c: Channel| move |s: &Sample| -s.value(c);
    let mut channels = vec![
        raw("11HEAD000000ACX0", "Head acceleration X", Unit::G, &|s| {
            s.head_accel_m_per_s2[0] / G
        }),
        raw("11HEAD000000ACZ0", "Head acceleration Z", Unit::G, &|s| {
            -s.head_accel_m_per_s2[1] / G
        }),
        raw(
            "11HEAD000000ACR0",
            "Head acceleration resultant",
            Unit::G,
            &ch(Channel::HeadAG),
        ),
    ];
    if !head.times.is_empty() {
        channels.extend([
            filtered(
                "11HEAD000000ACXA",
                "Head acceleration X CFC 1000",
                head.ax_g.clone(),
            ),
            filtered(
                "11HEAD000000ACZA",
                "Head acceleration Z CFC 1000",
                head.ay_g.iter().map(|a| -a).collect(),
            ),
            filtered(
                "11HEAD000000ACRA",
                "Head acceleration resultant CFC 1000",
                head.resultant_g(),
            ),
        ]);
    }
    channels.extend([
        raw(
            "10VEHC0000CGACX0",
            "Vehicle acceleration X (body 1)",
            Unit::MPerS2,
            &ch(Channel::A1),
        ),
        raw(
            "10VEHC0000CGVEX0",
            "Vehicle velocity X (body 1)",
            Unit::MPerS,
            &ch(Channel::V1),
        ),
        raw(
            "10VEHC0000CGDSX0",
            "Vehicle displacement X (body 1)",
            Unit::M,
            &ch(Channel::X1),
        ),
        raw(
            "11CHST000000ANY0",
            "Torso angle Y",
            Unit::Rad,
            &neg(Channel::Theta2),
        ),
        raw(
            "11CHST000000AVY0",
            "Torso angular velocity Y",
            Unit::RadPerS,
            &neg(Channel::Omega2),
        ),
        raw(
            "11CHST000000AAY0",
            "Torso angular acceleration Y",
            Unit::RadPerS2,
            &neg(Channel::Eps2),
        ),
        raw(
            "11HEAD000000ANY0",
            "Neck/head angle Y",
            Unit::Rad,
            &neg(Channel::Theta3),
        ),
        raw(
            "11HEAD000000AVY0",
            "Neck/head angular velocity Y",
            Unit::RadPerS,
            &neg(Channel::Omega3),
        ),
        raw(
            "11HEAD000000AAY0",
            "Neck/head angular acceleration Y",
            Unit::RadPerS2,
            &neg(Channel::Eps3),
        ),
        raw(
            "10DASB000000FOR0",
            "Head contact force resultant",
            Unit::N,
            &ch(Channel::ContactForce),
        ),
        raw(
            "10DASB000000DSR0",
            "Head penetration into the panel",
            Unit::M,
            &ch(Channel::Penetration),
        ),
        raw("11CHST000000ACX0", "Chest acceleration X", Unit::G, &|s| {
            s.chest_accel_m_per_s2[0] / G
        }),
        raw("11CHST000000ACZ0", "Chest acceleration Z", Unit::G, &|s| {
            -s.chest_accel_m_per_s2[1] / G
        }),
        raw(
            "11CHST000000ACR0",
            "Chest acceleration resultant",
            Unit::G,
            &ch(Channel::ChestAG),
        ),
        raw(
            "11NECKLO0000FOX0",
            "Neck shear force X (neck hinge)",
            Unit::N,
            &ch(Channel::NeckShear),
        ),
        raw(
            "11NECKLO0000FOZ0",
            "Neck axial force Z, tension positive (neck hinge)",
            Unit::N,
            &ch(Channel::NeckAxial),
        ),
        raw(
            "11NECKLO0000MOY0",
            "Neck moment Y, flexion positive (neck hinge)",
            Unit::Nm,
            &ch(Channel::NeckMoment),
        ),
        raw(
            "11HEAD000000DSX0",
            "Head excursion X relative to the vehicle",
            Unit::M,
            &ch(Channel::HeadExcursionX),
        ),
    ]);
    if !body.times.is_empty() {
        let chest = |code, name, values| filtered_as(code, name, Unit::G, "180", values);
        let neck = |code, name, unit, values| filtered_as(code, name, unit, "600", values);
        channels.extend([
            chest(
                "11CHST000000ACXC",
                "Chest acceleration X CFC 180",
                body.chest_ax_g.clone(),
            ),
            chest(
                "11CHST000000ACZC",
                "Chest acceleration Z CFC 180",
                body.chest_ay_g.iter().map(|a| -a).collect(),
            ),
            chest(
                "11CHST000000ACRC",
                "Chest acceleration resultant CFC 180",
                body.chest_resultant_g(),
            ),
            neck(
                "11NECKLO0000FOXB",
                "Neck shear force X CFC 600",
                Unit::N,
                body.neck_shear_n.clone(),
            ),
            neck(
                "11NECKLO0000FOZB",
                "Neck axial force Z CFC 600, tension positive",
                Unit::N,
                body.neck_axial_n.clone(),
            ),
            neck(
                "11NECKLO0000MOYB",
                "Neck moment Y CFC 600, flexion positive",
                Unit::Nm,
                body.neck_moment_n_m.clone(),
            ),
        ]);
    }
    let tool = format!("occupant {}", env!("CARGO_PKG_VERSION"));
    let mut header = Header::default();
    for (name, value) in [
        ("Data format edition number", "1.6".to_owned()),
        ("Laboratory name", "NOVALUE".to_owned()),
        ("Laboratory contact name", "NOVALUE".to_owned()),
        ("Laboratory test ref. number", "NOVALUE".to_owned()),
        ("Customer name", "NOVALUE".to_owned()),
        ("Customer test ref. number", "NOVALUE".to_owned()),
        ("Project ref. number", "NOVALUE".to_owned()),
        (
            "Title",
            format!(
                "{tool}: scenario {} ({} solver), simulation",
                info.scenario, info.solver
            ),
        ),
        ("Medium No./number of media", "1/1".to_owned()),
        ("Timestamp", "NOVALUE".to_owned()),
        ("Type of the test", "NOVALUE".to_owned()),
        ("Subtype of the test", "NOVALUE".to_owned()),
        ("Regulation", "NOVALUE".to_owned()),
        ("Date of the test", "NOVALUE".to_owned()),
        ("Data source", "simulation".to_owned()),
        ("Software name", "occupant".to_owned()),
        ("Software version", env!("CARGO_PKG_VERSION").to_owned()),
        ("Scenario", info.scenario.to_owned()),
        ("Scenario file", info.source.to_owned()),
        ("Solver", info.solver.to_owned()),
        (
            "Comments",
            format!(
                "data source: simulation by {tool}, planar three-body occupant model, {} solver; signs SAE J211 (+X forward, +Z down)",
                info.solver
            ),
        ),
        ("Number of test objects", "1".to_owned()),
        ("Name of test object 1", "NOVALUE".to_owned()),
    ] {
        header.set(name, &header_value(&value));
    }
    MmeTest {
        name: info.scenario.to_owned(),
        header,
        data_source: header_value(&format!("simulation ({tool}, {} solver)", info.solver)),
        channels,
    }
}
