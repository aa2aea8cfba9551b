//! The chest's and the neck's criteria and the FMVSS 208 table: what a test
//! reports beside the head's HIC. In this model the chest is the torso's
//! CG (a rigid rod: no deflection) and the neck is the hinge at the torso's
//! top (a lower-neck joint, not the upper-neck load cell FMVSS 208 reads).

use serde::Serialize;

/// The FMVSS 208 limit on HIC15 (the mid-size male).
pub const HIC15_LIMIT: f64 = 700.0;
/// The FMVSS 208 limit on HIC36.
pub const HIC36_LIMIT: f64 = 1000.0;
/// The FMVSS 208 limit on the chest's cumulative 3 ms acceleration \[g\].
pub const CHEST_A3MS_LIMIT_G: f64 = 60.0;
/// The FMVSS 208 limit on the neck's peak tension \[N\] (mid-size male).
pub const NECK_TENSION_LIMIT_N: f64 = 4170.0;
/// The FMVSS 208 limit on the neck's peak compression \[N\].
pub const NECK_COMPRESSION_LIMIT_N: f64 = 4000.0;
/// The FMVSS 208 limit on Nij.
pub const NIJ_LIMIT: f64 = 1.0;

/// The critical values Nij normalizes by (FMVSS 208 S6.6, 49 CFR 571.208).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NijIntercepts {
    /// Axial tension \[N\].
    pub tension_n: f64,
    /// Axial compression \[N\].
    pub compression_n: f64,
    /// Flexion moment \[N·m\].
    pub flexion_n_m: f64,
    /// Extension moment \[N·m\].
    pub extension_n_m: f64,
}

/// The in-position mid-size male's (Hybrid III 50th) intercepts.
pub const NIJ_INTERCEPTS_MID_MALE: NijIntercepts = NijIntercepts {
    tension_n: 6806.0,
    compression_n: 6160.0,
    flexion_n_m: 310.0,
    extension_n_m: 135.0,
};

/// Nij's largest value over a run, and where and in which of its four
/// modes it was reached.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Nij {
    /// max over t of F/F_c + M/M_c, each term by the intercept of its sign.
    pub value: f64,
    /// The sample index of the largest value (0 for an empty signal).
    pub index: usize,
    /// `"NTF"`, `"NTE"`, `"NCF"` or `"NCE"`: tension or compression, flexion
    /// or extension, at that sample.
    pub mode: &'static str,
}

/// Nij of an axial force (tension positive) and a moment (flexion
/// positive), sample by sample: at each sample the axial force over the
/// intercept of its sign plus the moment over the intercept of its sign
/// (FMVSS 208 S6.6(b)); the largest. The samples must be the channels
/// filtered as the standard asks (CFC 600).
pub fn nij(axial_n: &[f64], moment_n_m: &[f64], c: &NijIntercepts) -> Nij {
    let mut best = Nij {
        value: 0.0,
        index: 0,
        mode: "NTF",
    };
    for (i, (&f, &m)) in axial_n.iter().zip(moment_n_m).enumerate() {
        let (ff, tension) = if f >= 0.0 {
            (f / c.tension_n, true)
        } else {
            (-f / c.compression_n, false)
        };
        let (mm, flexion) = if m >= 0.0 {
            (m / c.flexion_n_m, true)
        } else {
            (-m / c.extension_n_m, false)
        };
        let n = ff + mm;
        if n > best.value {
            best = Nij {
                value: n,
                index: i,
                mode: match (tension, flexion) {
                    (true, true) => "NTF",
                    (true, false) => "NTE",
                    (false, true) => "NCF",
                    (false, false) => "NCE",
                },
            };
        }
    }
    best
}

/// One criterion of a run against its FMVSS 208 limit: what a test's
/// injury table holds. A criterion of the model's occupant, judged by its
/// limit only: no statement of the solvers' agreement.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Criterion {
    /// Its name, as the table prints it (`HIC15`, `chest a3ms`, …).
    pub criterion: &'static str,
    /// The run's value, in `unit`.
    pub value: f64,
    /// The FMVSS 208 limit, in `unit`.
    pub limit: f64,
    /// The unit (`""` for a dimensionless figure).
    pub unit: &'static str,
    /// `value ≤ limit`.
    pub within_limit: bool,
}

impl Criterion {
    /// A criterion's row; a value that is not a number is not within.
    pub fn new(criterion: &'static str, value: f64, limit: f64, unit: &'static str) -> Criterion {
        Criterion {
            criterion,
            value,
            limit,
            unit,
            within_limit: value <= limit,
        }
    }

    /// The word a table prints for it: "within" or "exceeds" (never
    /// "pass", which is the solvers' agreement).
    pub fn word(&self) -> &'static str {
        if self.within_limit {
            "within"
        } else {
            "exceeds"
        }
    }
}

/// The names of the FMVSS 208 table's rows, in its order.
pub const CRITERIA: [&str; 6] = [
    "HIC15",
    "HIC36",
    "chest a3ms",
    "neck tension",
    "neck compression",
    "Nij",
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Nij against values worked by hand, one per mode.
    #[test]
    fn val_nij_takes_each_term_by_the_intercept_of_its_sign() {
        let c = NIJ_INTERCEPTS_MID_MALE;
        // tension 3403 N (0.5) and flexion 155 N·m (0.5): NTF = 1.0
        let n = nij(&[3403.0], &[155.0], &c);
        assert!((n.value - 1.0).abs() < 1e-12 && n.mode == "NTF", "{n:?}");
        // tension 680.6 N (0.1) and extension 67.5 N·m (0.5): NTE = 0.6
        let n = nij(&[680.6], &[-67.5], &c);
        assert!((n.value - 0.6).abs() < 1e-12 && n.mode == "NTE", "{n:?}");
        // compression 3080 N (0.5) and flexion 31 N·m (0.1): NCF = 0.6
        let n = nij(&[-3080.0], &[31.0], &c);
        assert!((n.value - 0.6).abs() < 1e-12 && n.mode == "NCF", "{n:?}");
        // compression 616 N (0.1), extension 13.5 N·m (0.1): NCE = 0.2
        let n = nij(&[-616.0], &[-13.5], &c);
        assert!((n.value - 0.2).abs() < 1e-12 && n.mode == "NCE", "{n:?}");
        // the largest over time, at its index
        let n = nij(&[0.0, 3403.0, -616.0], &[0.0, 155.0, -13.5], &c);
        assert_eq!((n.index, n.mode), (1, "NTF"));
        // nothing loaded: 0
        assert_eq!(nij(&[], &[], &c).value, 0.0);
    }

    #[test]
    fn a_criterion_is_within_its_limit_only_at_or_below_it() {
        assert!(Criterion::new("HIC15", 700.0, HIC15_LIMIT, "").within_limit);
        assert!(!Criterion::new("HIC15", 700.1, HIC15_LIMIT, "").within_limit);
        assert!(!Criterion::new("Nij", f64::NAN, NIJ_LIMIT, "").within_limit);
        assert_eq!(Criterion::new("Nij", 2.0, NIJ_LIMIT, "").word(), "exceeds");
    }
}
