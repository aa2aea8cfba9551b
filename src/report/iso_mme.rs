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
//!
//! Every channel but the filtered three is sampled at the output interval
//! from the first sample; the filtered three on the 10 kHz grid the HIC in
//! `summary.json` uses.

use crate::history::iso_mme::{Header, MmeChannel, MmeTest};
use crate::history::{Channel, Sample, Unit};
use crate::injury::FilteredHead;
use crate::injury::hic::G;

/// What a dataset's test header says of the run.
pub struct RunInfo<'a> {
    pub scenario: &'a str,
    pub source: &'a str,
    pub solver: &'a str,
    pub output_interval_s: f64,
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
pub fn run_dataset(info: &RunInfo<'_>, history: &[Sample], head: &FilteredHead) -> MmeTest {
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
    let filtered = |code: &str, name: &str, values: Vec<f64>| MmeChannel {
        code: code.to_owned(),
        name: name.to_owned(),
        unit: Unit::G,
        cfc: "1000",
        t0_s: head.times.first().copied().unwrap_or(0.0),
        dt_s: 1e-4,
        values,
    };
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
    ]);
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
        header.set(name, &value);
    }
    MmeTest {
        name: info.scenario.to_owned(),
        header,
        data_source: format!("simulation ({tool}, {} solver)", info.solver),
        channels,
    }
}
