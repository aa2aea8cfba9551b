//! A sweep's `summary.json`: the design, the parameters, the counts, the
//! shard, and the time taken. Everything but `timing` is the same for the
//! same sweep however it was run (threads, shards merged, resumed).

use super::design::Design;
use super::file::{SweepFile, Values};
use super::fingerprint::{Fingerprint, Input};
use serde::{Deserialize, Serialize};

/// One parameter as the summary shows it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParameterSummary {
    /// The parameter's scenario key (`[[parameter]] key`).
    pub key: String,
    /// A grid's values, in run order.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub values: Option<Vec<f64>>,
    /// A range's first value.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub from: Option<f64>,
    /// A range's last value.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub to: Option<f64>,
    /// A range's spacing, `linear` or `log`.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub spacing: Option<String>,
}

/// Shard K of N.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardSummary {
    /// K, this shard's number.
    pub index: u64,
    /// N, the number of shards.
    pub count: u64,
}

/// How long it took: the only fields that differ between runs of the same
/// sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Wall time of this invocation, validation and report included \[s\].
    pub elapsed_s: f64,
    /// Wall time spent running (after validation, before the report) \[s\].
    pub running_s: f64,
    /// Runs run by this invocation (not those kept by `--resume`).
    pub runs_run: u64,
    /// `runs_run` / `running_s`.
    pub runs_per_s: f64,
    /// Worker threads (`--jobs`); `null` for a merge.
    pub jobs: Option<usize>,
    /// A merge: each part's timing, in shard order.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub parts: Option<Vec<Timing>>,
}

/// Everything `summary.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    /// The sweep's `name`.
    pub sweep: String,
    /// The tool and its version, e.g. `occupant 0.1.0`.
    pub tool: String,
    /// SHA-256 of the build, the bytes of every file the sweep reads
    /// (`inputs`) and the sweep's settings: parts with the same fingerprint
    /// belong to the same sweep.
    pub fingerprint: String,
    /// The platform that ran the sweep: target triple and math library
    /// ([`platform`](super::fingerprint::platform)); empty in a summary
    /// written before it was recorded.
    #[serde(default)]
    pub platform: String,
    /// SHA-256 of the executable that ran the sweep.
    #[serde(default)]
    pub build: String,
    /// Every file the sweep and its runs read, with its SHA-256.
    #[serde(default)]
    pub inputs: Vec<Input>,
    /// The base scenario as the sweep file names it.
    pub base: String,
    /// The sweep file's `solvers`.
    pub solvers: String,
    /// The sweep file's `design`.
    pub design: String,
    /// A Latin hypercube's `samples`.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub samples: Option<u64>,
    /// A Latin hypercube's `seed`.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub seed: Option<u64>,
    /// Each parameter, in file order.
    pub parameters: Vec<ParameterSummary>,
    /// The base scenario's run plan (analytic method, steps, tolerances,
    /// output grid): every run uses it, as `occupant run` would, except
    /// where a parameter varies one of its keys.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub plan: Option<crate::scenario::RunPlan>,
    /// Runs in the whole design.
    pub runs: u64,
    /// `null` for the whole sweep (unsharded, or shards merged).
    pub shard: Option<ShardSummary>,
    /// Runs this folder holds when complete (all, or the shard's).
    pub runs_here: u64,
    /// Whether every run of this folder has its row.
    pub complete: bool,
    /// Rows with `status = ok` and `status = error`.
    pub ok: u64,
    /// Rows with `status = error`.
    pub error: u64,
    /// How long the sweep took.
    pub timing: Timing,
}

impl SweepSummary {
    /// The summary of `file`'s sweep with no run counted yet.
    pub fn of(file: &SweepFile, fingerprint: &Fingerprint) -> SweepSummary {
        let parameters = file
            .parameters
            .iter()
            .enumerate()
            .map(|(i, p)| match (&file.design, &p.values) {
                (Design::Grid { values }, _) => ParameterSummary {
                    key: p.key.clone(),
                    values: Some(values[i].clone()),
                    from: None,
                    to: None,
                    spacing: None,
                },
                (
                    Design::LatinHypercube { .. },
                    Values::Range {
                        from, to, spacing, ..
                    },
                ) => ParameterSummary {
                    key: p.key.clone(),
                    values: None,
                    from: Some(*from),
                    to: Some(*to),
                    spacing: Some(spacing.name().to_owned()),
                },
                (Design::LatinHypercube { .. }, Values::List(_)) => {
                    unreachable!("a latin_hypercube parameter is a range")
                }
            })
            .collect();
        let (samples, seed) = match file.design {
            Design::LatinHypercube { samples, seed, .. } => (Some(samples), Some(seed)),
            Design::Grid { .. } => (None, None),
        };
        SweepSummary {
            sweep: file.name.clone(),
            tool: format!("occupant {}", env!("CARGO_PKG_VERSION")),
            fingerprint: fingerprint.value.clone(),
            platform: fingerprint.platform.clone(),
            build: fingerprint.build.clone(),
            inputs: fingerprint.inputs.clone(),
            base: file.base.clone(),
            solvers: file.solvers.name().to_owned(),
            design: file.design.name().to_owned(),
            samples,
            seed,
            parameters,
            plan: None,
            runs: file.design.len(),
            shard: None,
            runs_here: file.design.len(),
            complete: false,
            ok: 0,
            error: 0,
            timing: Timing {
                elapsed_s: 0.0,
                running_s: 0.0,
                runs_run: 0,
                runs_per_s: 0.0,
                jobs: None,
                parts: None,
            },
        }
    }

    /// The summary as pretty-printed JSON (`summary.json`), newline-terminated.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("summary serializes");
        s.push('\n');
        s
    }
}
