//! Scenarios: what the user wrote (a TOML file) turned into validated,
//! SI-unit values. Solvers only ever see a [`Scenario`].
//!
//! Reading is two steps: the text is deserialized into the raw structs of
//! [`raw`] (serde, unknown keys denied, every value kept with its place in
//! the file), then [`Scenario::from_raw`] checks every rule and resolves
//! every default, naming the file, the value's line and column, the dotted
//! key, the value and the rule. A sweep sets values on the raw structs by
//! their dotted path and runs the same validation. Every key, unit, default
//! and rule is written once, in [`raw`]'s doc comments, which [`keys`] turns
//! into `docs/reference/scenario-keys.md`.

mod contact;
mod error;
pub mod keys;
pub mod limits;
mod plan;
mod pulse;
pub mod raw;
mod reader;
mod resolved;

pub use contact::{ContactLaw, convex_counter_clockwise};
pub use error::{ScenarioError, number, quoted};
pub use plan::{AnalyticPlan, EnginePlan, RunPlan};
pub use pulse::{G as STANDARD_GRAVITY_M_PER_S2, MAX_CACHED_TABLES, PulseShape, TableCache};

use crate::history::Channel;
pub use raw::{Leaf, RawScenario};
use reader::{Rule, Section, field};
pub use resolved::Resolved;
use std::path::Path;

/// The paper's case, compiled into the binary from `scenarios/paper.toml`.
pub const BUILT_IN_PAPER: &str = include_str!("../../scenarios/paper.toml");
/// How the built-in scenario is named in messages.
pub const BUILT_IN_NAME: &str = "<built-in paper scenario>";

/// A run may write at most this many rows per history: beyond it the output
/// grid is almost certainly a unit slip (and would fill the disk).
pub const MAX_ROWS: u64 = 10_000_000;

/// Default RK4 step of the analytic solver, from the convergence study in
/// `scenarios/README.md`: at 1e-4 s the paper run's end angles are within
/// 1e-9 rad of a 1e-6 s run, and the step divides the default output interval.
pub const DEFAULT_ANALYTIC_DT_S: f64 = 1e-4;
/// The analytic method of a scenario that names neither a method nor a key
/// of one (`dt_s`, `rtol`, `atol`), for every command alike: DOP853, because
/// it controls its own error (the angles within 1e-9 rad at its default
/// tolerances) on any scenario, where RK4's fixed step is right only where
/// a convergence study chose it (a stiffer spring or a shorter impact than
/// the studied ones needs a smaller step, which nobody named).
pub const DEFAULT_ANALYTIC_METHOD: AnalyticMethod = AnalyticMethod::Dop853;
/// Default relative tolerance of the analytic solver's DOP853: the angles
/// of the paper, paper_impact and sled_half_sine runs are then within 5e-11
/// rad of a converged reference at every output time, 20 times inside the
/// 1e-9 rad asked (at 1e-10 the paper's θ3 is off by 6.5e-10, too near it);
/// measured in `tests/dop853_validation.rs`, listed in scenarios/README.md
/// ("The analytic methods").
pub const DEFAULT_ANALYTIC_RTOL: f64 = 1e-11;
/// Default absolute tolerance of DOP853 (in each state's unit: m, rad, m/s,
/// rad/s, J): an error floor for components near zero, far below the 1e-9
/// rad the angles are held to.
pub const DEFAULT_ANALYTIC_ATOL: f64 = 1e-13;
/// Default sampling of the written histories: 10 kHz, the rate crash data
/// are compared at (ISO/TS 18571, SAE J211 channel classes).
pub const DEFAULT_OUTPUT_INTERVAL_S: f64 = 1e-4;
/// Default Rapier step without a `[contact]` law, with Richardson
/// extrapolation: the cheapest setting on the measured frontier
/// (`scenarios/README.md`, "The engine's accuracy per cost") that brings the
/// paper scenario's θ3 within 2e-6 rad of the analytic solver (1.0e-6 rad,
/// at 0.36 of the cost of the old default, 1e-5 s and 4 substeps alone).
pub const DEFAULT_ENGINE_DT_S: f64 = 1e-4;
/// Default solver substeps per Rapier step without a law.
pub const DEFAULT_ENGINE_SUBSTEPS: u32 = 4;
/// Default Rapier step under a `[contact]` law, with Richardson
/// extrapolation through the impact: the cheapest on the frontier that
/// brings `paper_impact`'s HIC15, peak head acceleration and θ3 ten times
/// closer to the analytic solver than the old default did. It costs 1.2 to
/// 1.35 times the old default's wall time (the same instruction count):
/// `scenarios/README.md`, `[engine]`, has the figures and the cheaper
/// alternative.
pub const DEFAULT_ENGINE_IMPACT_DT_S: f64 = 1.25e-5;
/// Default solver substeps per Rapier step under a law: one substep at a
/// quarter of the step beats four at the step (the explicit contact force
/// is held over a whole step, not a substep).
pub const DEFAULT_ENGINE_IMPACT_SUBSTEPS: u32 = 1;
/// Most substeps accepted: beyond this a smaller `dt_s` is the better tool.
pub const MAX_ENGINE_SUBSTEPS: u32 = 64;
/// Standard gravity rounded as in the paper.
pub const DEFAULT_GRAVITY_M_PER_S2: f64 = 9.81;

/// A validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Where the scenario came from, as messages name it.
    pub file: std::path::PathBuf,
    /// Output folder name: letters, digits, '-' and '_' only.
    pub name: String,
    /// `description`: free text about the case, if given.
    pub description: Option<String>,
    /// `[vehicle]`: body 1 and how it moves.
    pub vehicle: Vehicle,
    /// `[occupant]`: bodies 2 and 3 and their joints.
    pub occupant: Occupant,
    /// `[initial]`: the state at t = 0 besides body 1's speed.
    pub initial: Initial,
    /// `[environment] gravity_m_per_s2`: g \[m/s²\], acting along −y (9.81 by
    /// default, as in the paper).
    pub gravity_m_per_s2: f64,
    /// `[simulation]`: the time span and output sampling.
    pub simulation: Simulation,
    /// `[analytic]`: the analytic solver's method and step or tolerances.
    pub analytic: AnalyticSettings,
    /// `[engine]`: the Rapier engine's step and substeps.
    pub engine: EngineSettings,
    /// The head circle; required when there are panels.
    pub head: Option<HeadSpec>,
    /// Convex panels fixed to body 1; none means no contact.
    pub panels: Vec<PanelSpec>,
    /// `[tolerance]`: what `occupant check` accepts between the solvers.
    pub tolerance: Tolerances,
    /// The compliant contact law; `None`: no contact force.
    pub contact: Option<ContactLaw>,
    /// The files its loading read besides the scenario file (a pulse
    /// table, a dataset's files): inputs an output folder may not hold.
    pub read_files: Vec<std::path::PathBuf>,
}

/// `[tolerance]`: what `occupant check` accepts between the engine and
/// the analytic solver.
#[derive(Clone, Debug, PartialEq)]
pub struct Tolerances {
    /// Channels (by column name) judged by their max |difference| in their
    /// own unit; every other channel by max |difference| / max |reference|.
    /// A scenario may name only the channels of [`Channel::ALL`]; `occupant
    /// compare` any column.
    pub max_abs: Vec<(String, f64)>,
    /// `max_rel_to_peak`: the bound on max |difference| / max |reference| of
    /// every channel not in `max_abs`.
    pub max_rel_to_peak: f64,
    /// `contact_time_s`: the bound on the difference in the first contact's time \[s\].
    pub contact_time_s: f64,
    /// `closing_speed_rel`: the bound on the first contact's closing speed
    /// difference / reference.
    pub closing_speed_rel: f64,
    /// Least ISO/TS 18571 overall rating of every rated channel.
    pub iso18571_min: f64,
    /// Under a `[contact]` law: |HIC15 and HIC36 difference| / reference.
    pub hic_rel: f64,
    /// |peak head acceleration difference| / reference.
    pub peak_head_accel_rel: f64,
    /// |contact duration difference|.
    pub contact_duration_s: f64,
    /// A candidate that does not cover the reference's span (to within one
    /// reference sample interval at each end) is a note, not a failure.
    pub allow_partial: bool,
}

/// Default `[tolerance] max_abs`: the bounds the engine meets on the paper
/// scenario at its default step with margin (issue figures: x1 3.4e-5 m, v1
/// 1.2e-3 m/s, θ2 6.5e-5 rad, θ3 1.6e-4 rad).
pub const DEFAULT_MAX_ABS: [(Channel, f64); 4] = [
    (Channel::X1, 1e-4),
    (Channel::V1, 5e-3),
    (Channel::Theta2, 2e-4),
    (Channel::Theta3, 5e-4),
];
/// Default `[tolerance] max_rel_to_peak`: 0.05 % of the channel's peak (the
/// engine's rates are within 1.8e-4 on the paper scenario).
pub const DEFAULT_MAX_REL_TO_PEAK: f64 = 5e-4;
/// Default `[tolerance] contact_time_s` (measured 1.8e-6 s on the paper).
pub const DEFAULT_CONTACT_TIME_S: f64 = 1e-5;
/// Default `[tolerance] closing_speed_rel` (measured 8e-5 on the paper).
pub const DEFAULT_CLOSING_SPEED_REL: f64 = 2e-3;
/// Default `[tolerance] iso18571_min`: the standard's "excellent" grade.
pub const DEFAULT_ISO18571_MIN: f64 = 0.94;
/// Default `[tolerance] hic_rel` and `peak_head_accel_rel`: 2 % (measured
/// 2e-4 and 1e-4 on the impact scenarios at the default steps).
pub const DEFAULT_HIC_REL: f64 = 0.02;
/// Default `[tolerance] peak_head_accel_rel`: 2 %.
pub const DEFAULT_PEAK_HEAD_ACCEL_REL: f64 = 0.02;
/// Default `[tolerance] contact_duration_s`: 0.1 ms (measured 3e-6 s).
pub const DEFAULT_CONTACT_DURATION_S: f64 = 1e-4;

fn default_max_abs() -> Vec<(String, f64)> {
    DEFAULT_MAX_ABS
        .iter()
        .map(|(c, v)| (c.name().to_owned(), *v))
        .collect()
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            max_abs: default_max_abs(),
            max_rel_to_peak: DEFAULT_MAX_REL_TO_PEAK,
            contact_time_s: DEFAULT_CONTACT_TIME_S,
            closing_speed_rel: DEFAULT_CLOSING_SPEED_REL,
            iso18571_min: DEFAULT_ISO18571_MIN,
            hic_rel: DEFAULT_HIC_REL,
            peak_head_accel_rel: DEFAULT_PEAK_HEAD_ACCEL_REL,
            contact_duration_s: DEFAULT_CONTACT_DURATION_S,
            allow_partial: false,
        }
    }
}

/// `[head]`: the head as a circle on body 3.
#[derive(Clone, Debug, PartialEq)]
pub struct HeadSpec {
    /// `radius_m`: the head circle's radius \[m\].
    pub radius_m: f64,
    /// `center_from_neck_m`: the head centre's distance from the neck joint
    /// along body 3 \[m\] (l3/2 puts it at CG3).
    pub center_from_neck_m: f64,
}

/// One `[[panel]]`: a convex polygon in body 1's frame (x forward, y up,
/// origin at the hip joint).
#[derive(Clone, Debug, PartialEq)]
pub struct PanelSpec {
    /// `name`: the panel's name, as the summaries and figures name it.
    pub name: String,
    /// `points_m`: the polygon's corners (x, y) in body 1's frame \[m\].
    pub points_m: Vec<[f64; 2]>,
}

/// Body 1: car, legs and pelvis.
#[derive(Clone, Debug, PartialEq)]
pub struct Vehicle {
    /// The speed at t = 0, when car and occupant move together.
    pub speed_m_per_s: f64,
    /// The free front structure (`mass_kg`, `front_stiffness_n_per_m`) or a
    /// prescribed `[pulse]`.
    pub motion: VehicleMotion,
    /// c01, the front structure's damper \[N·s/m\] (0 by default; none
    /// under a `[pulse]`).
    pub front_damping_n_s_per_m: f64,
}

/// How body 1 moves.
#[derive(Clone, Debug, PartialEq)]
pub enum VehicleMotion {
    /// The paper's: a free mass on the front structure's linear spring.
    FrontStructure {
        /// `mass_kg`: m1, body 1's mass \[kg\].
        mass_kg: f64,
        /// `front_stiffness_n_per_m`: k01, the front structure's spring \[N/m\].
        front_stiffness_n_per_m: f64,
    },
    /// Prescribed by a crash pulse (`[pulse]`).
    Pulse(PulseShape),
}

impl Vehicle {
    /// The front structure's (mass, stiffness), when body 1 is free.
    pub fn front_structure(&self) -> Option<(f64, f64)> {
        match self.motion {
            VehicleMotion::FrontStructure {
                mass_kg,
                front_stiffness_n_per_m,
            } => Some((mass_kg, front_stiffness_n_per_m)),
            VehicleMotion::Pulse(_) => None,
        }
    }
}

/// Bodies 2 (torso) and 3 (neck and head) and their joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Occupant {
    /// `torso_mass_kg`: m2, body 2's mass \[kg\].
    pub torso_mass_kg: f64,
    /// `torso_length_m`: l2, body 2's length, hip to neck \[m\].
    pub torso_length_m: f64,
    /// `head_mass_kg`: m3, body 3's (neck and head's) mass \[kg\].
    pub head_mass_kg: f64,
    /// `head_length_m`: l3, body 3's length from the neck joint \[m\].
    pub head_length_m: f64,
    /// `hip_stiffness_n_m_per_rad`: k12, the hip's rotational spring on θ2 \[N·m/rad\].
    pub hip_stiffness_n_m_per_rad: f64,
    /// `neck_stiffness_n_m_per_rad`: k23, the neck's rotational spring on θ3 − θ2
    /// \[N·m/rad\].
    pub neck_stiffness_n_m_per_rad: f64,
    /// c12, the hip's damper on θ2 \[N·m·s/rad\] (0 by default).
    pub hip_damping_n_m_s_per_rad: f64,
    /// c23, the neck's damper on θ3 − θ2 \[N·m·s/rad\] (0 by default).
    pub neck_damping_n_m_s_per_rad: f64,
}

/// Initial state besides body 1's speed; every value defaults to 0.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Initial {
    /// `x1_m`: body 1's displacement at t = 0 \[m\].
    pub x1_m: f64,
    /// `theta2_rad`: θ2 at t = 0 \[rad\], from the vertical, forward positive.
    pub theta2_rad: f64,
    /// `theta3_rad`: θ3 at t = 0 \[rad\], from the vertical, forward positive.
    pub theta3_rad: f64,
    /// `omega2_rad_per_s`: θ̇2 at t = 0 \[rad/s\].
    pub omega2_rad_per_s: f64,
    /// `omega3_rad_per_s`: θ̇3 at t = 0 \[rad/s\].
    pub omega3_rad_per_s: f64,
}

/// Time span and output sampling.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulation {
    /// `t_end_s`: the run's end \[s\] (it starts at t = 0).
    pub t_end_s: f64,
    /// `output_interval_s`: the interval between output samples \[s\].
    pub output_interval_s: f64,
    /// End both runs at the head's first contact with a panel (default: run
    /// on through the panel, as the paper's curves do, with no contact force).
    pub stop_at_contact: bool,
}

/// How the analytic solver integrates the equations of motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnalyticMethod {
    /// Classical RK4 at the fixed step `dt_s`.
    Rk4,
    /// Adaptive Dormand–Prince 8(5,3) at the tolerances `rtol`, `atol`,
    /// with dense output.
    Dop853,
}

impl AnalyticMethod {
    /// The name the scenario key `[analytic] method` takes.
    pub const fn name(self) -> &'static str {
        match self {
            AnalyticMethod::Rk4 => "rk4",
            AnalyticMethod::Dop853 => "dop853",
        }
    }
}

/// Settings of the analytic solver.
#[derive(Clone, Debug, PartialEq)]
pub struct AnalyticSettings {
    /// RK4's step (unused by DOP853, which chooses its own).
    pub dt_s: f64,
    /// The method that runs, resolved once when the scenario is read and
    /// the same for every command (`run`, `check`, `sweep`, `compare`): the
    /// one named, else RK4 when `dt_s` is given, DOP853 when `rtol` or
    /// `atol` is, else [`DEFAULT_ANALYTIC_METHOD`].
    pub method: AnalyticMethod,
    /// DOP853's relative tolerance (unused by RK4).
    pub rtol: f64,
    /// DOP853's absolute tolerance (unused by RK4).
    pub atol: f64,
}

impl AnalyticSettings {
    /// The method that runs (see [`AnalyticSettings::method`]).
    pub fn method(&self) -> AnalyticMethod {
        self.method
    }
}

/// Settings of the Rapier cross-check.
#[derive(Clone, Debug, PartialEq)]
pub struct EngineSettings {
    /// Rapier step.
    pub dt_s: f64,
    /// Solver substeps per step (Rapier's `num_solver_iterations`).
    pub substeps: u32,
    /// Combine runs at dt and dt/2 as 2·y(dt/2) − y(dt).
    pub richardson: bool,
}

impl EngineSettings {
    /// The settings with no `[engine]` keys: Richardson extrapolation on,
    /// at [`DEFAULT_ENGINE_DT_S`] and [`DEFAULT_ENGINE_SUBSTEPS`], or under a
    /// contact law at [`DEFAULT_ENGINE_IMPACT_DT_S`] and
    /// [`DEFAULT_ENGINE_IMPACT_SUBSTEPS`]; the step no longer than the run.
    pub fn default_for(contact_law: bool, t_end_s: f64) -> EngineSettings {
        let (dt_s, substeps) = if contact_law {
            (DEFAULT_ENGINE_IMPACT_DT_S, DEFAULT_ENGINE_IMPACT_SUBSTEPS)
        } else {
            (DEFAULT_ENGINE_DT_S, DEFAULT_ENGINE_SUBSTEPS)
        };
        EngineSettings {
            dt_s: dt_s.min(t_end_s),
            substeps,
            richardson: true,
        }
    }
}

impl Scenario {
    /// The bytes this scenario takes in memory, itself and what it owns
    /// (its strings, panels, tolerances, a pulse table's rows): what a
    /// sweep counts against its bound on the scenarios it keeps.
    pub fn held_bytes(&self) -> usize {
        use std::mem::size_of;
        let path = |p: &std::path::Path| p.as_os_str().len();
        let table = match &self.vehicle.motion {
            VehicleMotion::Pulse(PulseShape::Table { samples }) => {
                samples.capacity() * size_of::<(f64, f64)>()
            }
            _ => 0,
        };
        let panels: usize = self
            .panels
            .iter()
            .map(|p| {
                size_of::<PanelSpec>()
                    + p.name.capacity()
                    + p.points_m.capacity() * size_of::<[f64; 2]>()
            })
            .sum();
        let tolerances: usize = self
            .tolerance
            .max_abs
            .iter()
            .map(|(k, _)| size_of::<(String, f64)>() + k.capacity())
            .sum();
        size_of::<Scenario>()
            + path(&self.file)
            + self.name.capacity()
            + self.description.as_ref().map_or(0, String::capacity)
            + table
            + panels
            + tolerances
            + self
                .read_files
                .iter()
                .map(|p| size_of::<std::path::PathBuf>() + path(p))
                .sum::<usize>()
    }

    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let read_error = |source| ScenarioError::Read {
            file: path.to_owned(),
            what: "the scenario",
            source,
        };
        // A regular file only (a FIFO or device is refused, not waited on),
        // at most the cap, so `/dev/zero` or a huge file cannot grow memory.
        let text =
            crate::io::read_capped_text(path, limits::MAX_SCENARIO_BYTES).map_err(read_error)?;
        let (parsed, read_files) = crate::io::recording_opens(|| Scenario::parse(&text, path));
        let mut scenario = parsed?;
        scenario.read_files = read_files;
        Ok(scenario)
    }

    /// The paper's scenario, built into the binary.
    pub fn built_in() -> Scenario {
        Scenario::parse(BUILT_IN_PAPER, Path::new(BUILT_IN_NAME))
            .expect("the built-in scenario is valid (tested)")
    }

    /// Parses and validates scenario text; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
        let raw = RawScenario::parse(text, file)?;
        Scenario::from_raw(&raw, file, Some(text))
    }

    /// Validates a raw scenario into a [`Scenario`]: every rule of the
    /// key reference, in one pass. `text` is the file's text the values'
    /// spans point into (for line and column in messages).
    pub fn from_raw(
        raw: &RawScenario,
        file: &Path,
        text: Option<&str>,
    ) -> Result<Scenario, ScenarioError> {
        Scenario::from_raw_with(raw, file, text, None)
    }

    /// [`from_raw`](Self::from_raw), a pulse table read through `tables`
    /// (once for all the scenarios built with it) when given.
    pub fn from_raw_with(
        raw: &RawScenario,
        file: &Path,
        text: Option<&str>,
        tables: Option<&TableCache>,
    ) -> Result<Scenario, ScenarioError> {
        let root = Section::new(file, text, "");
        let name = root.require_string(field!(raw, name), "the output folder name")?;
        if name.is_empty()
            || name.len() > limits::MAX_NAME_CHARS
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(root.invalid(field!(raw, name),
                format!(
                    "must be 1 to {} characters, only letters, digits, '-' and '_' (it names the output folder)",
                    limits::MAX_NAME_CHARS
                ),
            ));
        }
        let description = root.string(field!(raw, description))?.map(str::to_owned);

        let rv = root.required(&raw.vehicle, "vehicle")?;
        let v = root.sub("vehicle");
        let speed_m_per_s = v.require(
            field!(rv, speed_m_per_s),
            Rule::Range(limits::SPEED_M_PER_S),
        )?;
        let motion = match pulse::parse(&root, raw, tables)? {
            Some(shape) => {
                if let Some(field) = [
                    field!(rv, mass_kg),
                    field!(rv, front_stiffness_n_per_m),
                    field!(rv, front_damping_n_s_per_m),
                ]
                .into_iter()
                .find(|f| f.0.is_some())
                {
                    return Err(v.invalid(
                        field,
                        "does not apply with a [pulse]: the pulse prescribes body 1's motion, so its mass and front structure play no part; with [pulse], [vehicle] holds only speed_m_per_s",
                    ));
                }
                VehicleMotion::Pulse(shape)
            }
            None => VehicleMotion::FrontStructure {
                mass_kg: v.require(field!(rv, mass_kg), Rule::Range(limits::MASS_KG))?,
                front_stiffness_n_per_m: v.require(
                    field!(rv, front_stiffness_n_per_m),
                    Rule::Range(limits::STIFFNESS),
                )?,
            },
        };
        let vehicle = Vehicle {
            speed_m_per_s,
            motion,
            front_damping_n_s_per_m: v.number_or(
                field!(rv, front_damping_n_s_per_m),
                0.0,
                Rule::NonNegative,
            )?,
        };

        let ro = root.required(&raw.occupant, "occupant")?;
        let o = root.sub("occupant");
        let occupant = Occupant {
            torso_mass_kg: o.require(field!(ro, torso_mass_kg), Rule::Range(limits::MASS_KG))?,
            torso_length_m: o.require(field!(ro, torso_length_m), Rule::Range(limits::LENGTH_M))?,
            head_mass_kg: o.require(field!(ro, head_mass_kg), Rule::Range(limits::MASS_KG))?,
            head_length_m: o.require(field!(ro, head_length_m), Rule::Range(limits::LENGTH_M))?,
            hip_stiffness_n_m_per_rad: o.require(
                field!(ro, hip_stiffness_n_m_per_rad),
                Rule::Range(limits::STIFFNESS),
            )?,
            neck_stiffness_n_m_per_rad: o.require(
                field!(ro, neck_stiffness_n_m_per_rad),
                Rule::Range(limits::STIFFNESS),
            )?,
            hip_damping_n_m_s_per_rad: o.number_or(
                field!(ro, hip_damping_n_m_s_per_rad),
                0.0,
                Rule::NonNegative,
            )?,
            neck_damping_n_m_s_per_rad: o.number_or(
                field!(ro, neck_damping_n_m_s_per_rad),
                0.0,
                Rule::NonNegative,
            )?,
        };

        let ri = raw.initial.clone().unwrap_or_default();
        let i = root.sub("initial");
        let initial = Initial {
            x1_m: i.number_or(field!(ri, x1_m), 0.0, Rule::Range(limits::X1_M))?,
            theta2_rad: i.number_or(field!(ri, theta2_rad), 0.0, Rule::Range(limits::ANGLE_RAD))?,
            theta3_rad: i.number_or(field!(ri, theta3_rad), 0.0, Rule::Range(limits::ANGLE_RAD))?,
            omega2_rad_per_s: i.number_or(
                field!(ri, omega2_rad_per_s),
                0.0,
                Rule::Range(limits::RATE_RAD_PER_S),
            )?,
            omega3_rad_per_s: i.number_or(
                field!(ri, omega3_rad_per_s),
                0.0,
                Rule::Range(limits::RATE_RAD_PER_S),
            )?,
        };

        let re = raw.environment.clone().unwrap_or_default();
        let e = root.sub("environment");
        let gravity_m_per_s2 = e.number_or(
            field!(re, gravity_m_per_s2),
            DEFAULT_GRAVITY_M_PER_S2,
            Rule::Range(limits::GRAVITY_M_PER_S2),
        )?;

        let rs = root.required(&raw.simulation, "simulation")?;
        let s = root.sub("simulation");
        let t_end_s = s.require(field!(rs, t_end_s), Rule::Range(limits::T_END_S))?;
        let output_interval_s = s.number_or(
            field!(rs, output_interval_s),
            DEFAULT_OUTPUT_INTERVAL_S,
            Rule::Range(limits::STEP_S),
        )?;
        if output_interval_s > t_end_s {
            return Err(s.invalid(
                field!(rs, output_interval_s),
                format!("must not exceed simulation.t_end_s = {t_end_s}"),
            ));
        }
        // Counted in floating point before any grid is built: an integer
        // count could overflow (2e9 s at 1e-10 s is 2e19 rows).
        let rows = (t_end_s / output_interval_s).ceil() + 1.0;
        if rows > MAX_ROWS as f64 {
            return Err(s.invalid(field!(rs, output_interval_s),
                format!(
                    "gives {rows:.0} output rows over t_end_s = {t_end_s}; at most {MAX_ROWS} are allowed"
                ),
            ));
        }
        let simulation = Simulation {
            t_end_s,
            output_interval_s,
            stop_at_contact: s.bool_or(field!(rs, stop_at_contact), false)?,
        };

        let analytic = analytic(&root, raw, t_end_s)?;

        let head = match &raw.head {
            None => None,
            Some(rh) => {
                let h = root.sub("head");
                let center = h.require(field!(rh, center_from_neck_m), Rule::NonNegative)?;
                if center > occupant.head_length_m {
                    return Err(h.invalid(
                        field!(rh, center_from_neck_m),
                        format!(
                            "must lie on body 3: within [0, occupant.head_length_m = {}]",
                            occupant.head_length_m
                        ),
                    ));
                }
                Some(HeadSpec {
                    radius_m: h
                        .require(field!(rh, radius_m), Rule::Range(limits::HEAD_RADIUS_M))?,
                    center_from_neck_m: center,
                })
            }
        };
        let panels = panels(&root, raw)?;
        if !panels.is_empty() && head.is_none() {
            return Err(ScenarioError::Missing {
                file: file.to_owned(),
                key: "head".to_owned(),
                rule: "a [head] table (radius_m, center_from_neck_m) is required with [[panel]]"
                    .to_owned(),
            });
        }

        let tolerance = tolerance(&root, raw, file)?;

        let contact = match &raw.contact {
            None => None,
            Some(rc) => {
                let c = root.sub("contact");
                if panels.is_empty() {
                    return Err(c.invalid(
                        field!(rc, stiffness_n_per_m),
                        "a [contact] law needs at least one [[panel]] to act on",
                    ));
                }
                let exponent = c.number_or(
                    field!(rc, exponent),
                    1.0,
                    Rule::Range(limits::CONTACT_EXPONENT),
                )?;
                let unloading = c.number_or(field!(rc, unloading), 1.0, Rule::Positive)?;
                if unloading > 1.0 {
                    return Err(c.invalid(
                        field!(rc, unloading),
                        "must lie in (0, 1]: unloading never pushes harder than loading",
                    ));
                }
                Some(ContactLaw {
                    stiffness_n_per_m: c.require(
                        field!(rc, stiffness_n_per_m),
                        Rule::Range(limits::CONTACT_STIFFNESS),
                    )?,
                    exponent,
                    damping_n_s_per_m: c.number_or(
                        field!(rc, damping_n_s_per_m),
                        0.0,
                        Rule::Range(limits::CONTACT_DAMPING),
                    )?,
                    unloading,
                    friction: c.number_or(
                        field!(rc, friction),
                        0.0,
                        Rule::Range(limits::FRICTION),
                    )?,
                })
            }
        };

        // The engine's defaults depend on whether a law acts: see
        // `EngineSettings::default_for`.
        let defaults = EngineSettings::default_for(contact.is_some(), t_end_s);
        let rn = raw.engine.clone().unwrap_or_default();
        let n = root.sub("engine");
        let engine = {
            {
                let dt_s =
                    n.number_or(field!(rn, dt_s), defaults.dt_s, Rule::Range(limits::STEP_S))?;
                if dt_s > t_end_s {
                    return Err(n.invalid(
                        field!(rn, dt_s),
                        format!("must not exceed simulation.t_end_s = {t_end_s}"),
                    ));
                }
                EngineSettings {
                    dt_s,
                    substeps: n.integer_in(
                        field!(rn, substeps),
                        defaults.substeps,
                        1,
                        MAX_ENGINE_SUBSTEPS,
                    )?,
                    richardson: n.bool_or(field!(rn, richardson), defaults.richardson)?,
                }
            }
        };

        if contact.is_some() && injury_ratio(simulation.output_interval_s).is_none() {
            return Err(ScenarioError::Invalid {
                file: file.to_owned(),
                key: "simulation.output_interval_s".to_owned(),
                value: number(simulation.output_interval_s),
                rule: format!(
                    "under a [contact] law the solvers sample the head at every point of the 10 kHz grid the HIC is computed on, so the output interval must be p/q of 1e-4 s with q at most {MAX_INJURY_RATIO_DENOMINATOR} (1e-4, 2.5e-4, 1.3e-4 or 7e-5 s, say): round it"
                ),
            });
        }
        if contact.is_some() && simulation.stop_at_contact {
            return Err(ScenarioError::Invalid {
                file: file.to_owned(),
                key: "simulation.stop_at_contact".to_owned(),
                value: "true".to_owned(),
                rule: "a run that stops at the head's first contact never lets the [contact] law act, so it would report no impact: remove `stop_at_contact` to run through the impact, or the [contact] table to stop at the contact".to_owned(),
            });
        }

        let scenario = Scenario {
            file: file.to_owned(),
            name: name.to_owned(),
            description,
            vehicle,
            occupant,
            initial,
            gravity_m_per_s2,
            simulation,
            analytic,
            engine,
            head,
            panels,
            tolerance,
            contact,
            read_files: Vec::new(),
        };
        Ok(scenario)
    }
}

/// `[analytic]`: the method that runs, resolved once for every command, and
/// its settings.
fn analytic(
    root: &Section<'_>,
    raw: &RawScenario,
    t_end_s: f64,
) -> Result<AnalyticSettings, ScenarioError> {
    let default_analytic = AnalyticSettings {
        dt_s: DEFAULT_ANALYTIC_DT_S.min(t_end_s),
        method: DEFAULT_ANALYTIC_METHOD,
        rtol: DEFAULT_ANALYTIC_RTOL,
        atol: DEFAULT_ANALYTIC_ATOL,
    };
    let ra = raw.analytic.clone().unwrap_or_default();
    let a = root.sub("analytic");
    let analytic = {
        {
            let named = match a.string(field!(ra, method))? {
                None => None,
                Some("rk4") => Some(AnalyticMethod::Rk4),
                Some("dop853") => Some(AnalyticMethod::Dop853),
                Some(_) => {
                    return Err(a.invalid(field!(ra, method),
                            "must be \"rk4\" (fixed step dt_s) or \"dop853\" (adaptive, tolerances rtol and atol)",
                        ));
                }
            };
            let tolerance_key = [field!(ra, rtol), field!(ra, atol)]
                .into_iter()
                .find(|f| f.0.is_some());
            // The method is resolved here, once, for every command: the
            // one named, else the one the keys given belong to (RK4 for
            // `dt_s`, DOP853 for `rtol` / `atol`), else the default.
            // A key the method would ignore is refused, not silently dropped.
            let method = match (named, ra.dt_s.is_some(), tolerance_key) {
                (Some(AnalyticMethod::Dop853), true, _) => {
                    return Err(a.invalid(field!(ra, dt_s),
                            "is RK4's fixed step, and method = \"dop853\" chooses its own steps: remove it and set rtol / atol instead, or use method = \"rk4\"",
                        ));
                }
                (Some(AnalyticMethod::Rk4), _, Some(key)) => {
                    return Err(a.invalid(
                            key,
                            "is a tolerance of method = \"dop853\", and the method here is \"rk4\": set method = \"dop853\" to use it, or remove it",
                        ));
                }
                (None, true, Some(key)) => {
                    return Err(a.invalid(
                            key,
                            "is a tolerance of method = \"dop853\", and `dt_s` beside it is RK4's fixed step: name the method (method = \"rk4\" with dt_s, or method = \"dop853\" with rtol / atol) and remove the other's keys",
                        ));
                }
                (Some(m), _, _) => m,
                (None, true, None) => AnalyticMethod::Rk4,
                (None, false, Some(_)) => AnalyticMethod::Dop853,
                (None, false, None) => DEFAULT_ANALYTIC_METHOD,
            };
            let dt_s = a.number_or(
                field!(ra, dt_s),
                default_analytic.dt_s,
                Rule::Range(limits::STEP_S),
            )?;
            if dt_s > t_end_s {
                return Err(a.invalid(
                    field!(ra, dt_s),
                    format!("must not exceed simulation.t_end_s = {t_end_s}"),
                ));
            }
            AnalyticSettings {
                dt_s,
                method,
                rtol: a.number_or(
                    field!(ra, rtol),
                    DEFAULT_ANALYTIC_RTOL,
                    Rule::Range(limits::RTOL),
                )?,
                atol: a.number_or(
                    field!(ra, atol),
                    DEFAULT_ANALYTIC_ATOL,
                    Rule::Range(limits::ATOL),
                )?,
            }
        }
    };
    Ok(analytic)
}

/// `[[panel]]`: every panel, named uniquely, a convex polygon in the car.
fn panels(root: &Section<'_>, raw: &RawScenario) -> Result<Vec<PanelSpec>, ScenarioError> {
    let mut panels: Vec<PanelSpec> = Vec::new();
    let panel_tables = raw.panel.as_deref().unwrap_or_default();
    if panel_tables.len() > limits::MAX_PANELS {
        return Err(root.invalid_shown(
            "panel",
            reader::show(&toml::Value::Array(vec![
                toml::Value::Table(
                    toml::Table::new()
                );
                panel_tables.len()
            ])),
            None,
            format!(
                "{} panels: at most {} are allowed",
                panel_tables.len(),
                limits::MAX_PANELS
            ),
        ));
    }
    for (index, rp) in panel_tables.iter().enumerate() {
        let p = root.sub(&format!("panel[{index}]"));
        let name =
            p.require_string(field!(rp, name), "the panel's name, unique in the scenario")?;
        if !is_panel_name(name) {
            return Err(p.invalid(field!(rp, name), PANEL_NAME_RULE));
        }
        if panels.iter().any(|q| q.name == name) {
            return Err(p.invalid(
                field!(rp, name),
                "another panel has this name: names must be unique",
            ));
        }
        let points_m = p.points(field!(rp, points_m))?;
        if points_m.len() > limits::MAX_PANEL_POINTS {
            return Err(p.invalid(
                field!(rp, points_m),
                format!(
                    "panel {name:?} has {} points: at most {} are allowed",
                    points_m.len(),
                    limits::MAX_PANEL_POINTS
                ),
            ));
        }
        let reach = limits::PANEL_COORDINATE_M;
        if let Some((i, q)) = points_m
            .iter()
            .enumerate()
            .find(|(_, q)| q[0].abs() > reach || q[1].abs() > reach)
        {
            return Err(p.invalid(field!(rp, points_m),
                    format!(
                        "panel {name:?}: point {i} [{}, {}] is more than {reach} m from the hip in x or y: panels sit in the car",
                        q[0], q[1]
                    ),
                ));
        }
        if let Err(rule) = convex_counter_clockwise(&points_m) {
            return Err(p.invalid(field!(rp, points_m), format!("panel {name:?}: {rule}")));
        }
        panels.push(PanelSpec {
            name: name.to_owned(),
            points_m,
        });
    }
    Ok(panels)
}

/// `[tolerance]`: what `occupant check` accepts, each bound at its default
/// unless given.
fn tolerance(
    root: &Section<'_>,
    raw: &RawScenario,
    file: &Path,
) -> Result<Tolerances, ScenarioError> {
    let tolerance = match &raw.tolerance {
        None => Tolerances::default(),
        Some(rt) => {
            let t = root.sub("tolerance");
            let names: Vec<&str> = Channel::ALL.iter().map(|c| c.name()).collect();
            // Each entry overrides its own channel's bound; the defaults
            // of the channels it does not name stay.
            let mut max_abs = default_max_abs();
            if let Some(leaf) = &rt.max_abs {
                let toml::Value::Table(rm) = &leaf.value else {
                    return Err(t.invalid(field!(rt, max_abs), "must be a table"));
                };
                let m = t.sub("max_abs");
                if let Some(unknown) = rm.keys().find(|k| !names.contains(&k.as_str())) {
                    return Err(ScenarioError::UnknownKey {
                        file: file.to_owned(),
                        key: format!("tolerance.max_abs.{unknown}"),
                        allowed: names.join(", "),
                    });
                }
                for channel in Channel::ALL {
                    // an entry is placed at its table
                    let entry = rm.get(channel.name()).map(|value| Leaf {
                        value: value.clone(),
                        span: leaf.span.clone(),
                    });
                    if let Some(v) = m.optional((entry.as_ref(), channel.name()), Rule::Positive)? {
                        match max_abs.iter_mut().find(|(c, _)| c == channel.name()) {
                            Some(entry) => entry.1 = v,
                            None => max_abs.push((channel.name().to_owned(), v)),
                        }
                    }
                }
            }
            Tolerances {
                max_abs,
                max_rel_to_peak: t.number_or(
                    field!(rt, max_rel_to_peak),
                    DEFAULT_MAX_REL_TO_PEAK,
                    Rule::Positive,
                )?,
                contact_time_s: t.number_or(
                    field!(rt, contact_time_s),
                    DEFAULT_CONTACT_TIME_S,
                    Rule::Positive,
                )?,
                closing_speed_rel: t.number_or(
                    field!(rt, closing_speed_rel),
                    DEFAULT_CLOSING_SPEED_REL,
                    Rule::Positive,
                )?,
                iso18571_min: t.number_in(
                    field!(rt, iso18571_min),
                    DEFAULT_ISO18571_MIN,
                    0.0,
                    1.0,
                )?,
                hic_rel: t.number_or(field!(rt, hic_rel), DEFAULT_HIC_REL, Rule::Positive)?,
                peak_head_accel_rel: t.number_or(
                    field!(rt, peak_head_accel_rel),
                    DEFAULT_PEAK_HEAD_ACCEL_REL,
                    Rule::Positive,
                )?,
                contact_duration_s: t.number_or(
                    field!(rt, contact_duration_s),
                    DEFAULT_CONTACT_DURATION_S,
                    Rule::Positive,
                )?,
                allow_partial: t.bool_or(field!(rt, allow_partial), false)?,
            }
        }
    };
    Ok(tolerance)
}

/// The longest interval the solvers sample at when the head's impact is
/// resolved (a `[contact]` law): injury figures are computed at 10 kHz
/// (SAE J211 for CFC 1000), whatever the output interval.
pub const INJURY_SAMPLE_INTERVAL_S: f64 = 1e-4;

impl Simulation {
    /// The output times of this simulation.
    pub fn grid(&self) -> crate::history::OutputGrid {
        crate::history::OutputGrid::new(self.t_end_s, self.output_interval_s)
    }

    /// How many solver samples each output interval holds: 1, or under a
    /// contact law enough that the solver samples include every point of
    /// the 10 kHz grid the injury figures are computed on
    /// ([`INJURY_SAMPLE_INTERVAL_S`]), whatever the output interval: the
    /// sampling interval divides both (2.5e-4 s: 5e-5 s; 1.3e-4 s and 7e-5
    /// s: 1e-5 s), so the HIC does not depend on how often the histories
    /// are written. (Validation refuses an interval with no such divisor;
    /// see [`injury_ratio`].)
    pub fn samples_per_output(&self, contact_law: bool) -> u64 {
        if !contact_law {
            return 1;
        }
        injury_ratio(self.output_interval_s).map_or(1, |(p, _)| p)
    }

    /// Under a contact law: every how many solver samples one lies on the
    /// 10 kHz injury grid (1 when every sample does).
    pub fn injury_stride(&self, contact_law: bool) -> u64 {
        if !contact_law {
            return 1;
        }
        injury_ratio(self.output_interval_s).map_or(1, |(_, q)| q)
    }

    /// The times the solvers sample at: the output grid, refined by
    /// [`samples_per_output`](Self::samples_per_output).
    pub fn sampling_grid(&self, contact_law: bool) -> crate::history::OutputGrid {
        self.grid().refined(self.samples_per_output(contact_law))
    }
}

/// The rule of a panel's name: it goes into `runs.csv` cells, reports and
/// messages, so it holds only what a name needs (as a scenario's name).
const PANEL_NAME_RULE: &str = "must be 1 to 64 characters, not all blank, only ASCII letters, digits, space, '-', '_' and '.' (the name goes into runs.csv, reports and messages)";

const _: () = assert!(limits::MAX_NAME_CHARS == 64, "PANEL_NAME_RULE quotes it");

fn is_panel_name(name: &str) -> bool {
    !name.trim().is_empty()
        && name.chars().count() <= limits::MAX_NAME_CHARS
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, ' ' | '-' | '_' | '.'))
}

/// The largest denominator [`injury_ratio`] looks for: sampling at 1e-6 s
/// at the finest.
pub const MAX_INJURY_RATIO_DENOMINATOR: u64 = 100;

/// The output interval as p/q of [`INJURY_SAMPLE_INTERVAL_S`] in lowest
/// terms (q ≤ [`MAX_INJURY_RATIO_DENOMINATOR`]; to 1e-9 relative, as
/// decimal intervals are written): the solvers then sample every
/// interval/p = 1e-4/q s, and every q-th sample is on the 10 kHz grid.
/// `None` when no such q exists.
pub fn injury_ratio(output_interval_s: f64) -> Option<(u64, u64)> {
    let r = output_interval_s / INJURY_SAMPLE_INTERVAL_S;
    (1..=MAX_INJURY_RATIO_DENOMINATOR).find_map(|q| {
        let p = (r * q as f64).round();
        (p >= 1.0 && (r * q as f64 - p).abs() <= 1e-9 * p).then_some((p as u64, q))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regress_panel_name_is_refused_at_its_line_and_column() {
        let text = include_str!("../../scenarios/paper_impact.toml")
            .replace("name = \"instrument_panel\"", "name =   \"=HYPERLINK(1)\"");
        let line = text.lines().position(|l| l.contains("HYPERLINK")).unwrap() + 1;
        let e = Scenario::parse(&text, Path::new("s.toml")).unwrap_err();
        let m = e.to_string();
        assert!(
            m.starts_with(&format!(
                "s.toml:{line}:10: `panel[0].name` = \"=HYPERLINK(1)\": must be"
            )),
            "{m}"
        );
        for good in ["instrument panel", "ip-2_b.3"] {
            assert!(is_panel_name(good), "{good}");
        }
        for bad in ["", "  ", "a\nb", "a,b", "=x", "ü", &"n".repeat(65)] {
            assert!(!is_panel_name(bad), "{bad:?}");
        }
    }

    /// Pins: a refused value was named by its key alone; now by its line
    /// and column too, read from the raw struct's span.
    #[test]
    fn regress_a_refused_value_is_named_at_its_line_and_column() {
        let text = BUILT_IN_PAPER.replace("mass_kg = 1026.68", "mass_kg =  -1.0");
        let line = text.lines().position(|l| l.contains("-1.0")).unwrap() + 1;
        let m = Scenario::parse(&text, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            m.starts_with(&format!(
                "s.toml:{line}:12: `vehicle.mass_kg` = -1.0: must be a finite number from 0.001 to 1e18"
            )),
            "{m}"
        );
        // a string where a number is wanted: the rule, not serde's words
        let text = BUILT_IN_PAPER.replace("mass_kg = 1026.68", "mass_kg = \"heavy\"");
        let m = Scenario::parse(&text, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            m.starts_with(&format!(
                "s.toml:{line}:11: `vehicle.mass_kg` = \"heavy\": must be a number"
            )),
            "{m}"
        );
        // a table given as a value, at its place
        let text = "name = \"x\"\nvehicle = 5\n";
        let m = Scenario::parse(text, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            m.starts_with("s.toml:2:11: `vehicle` = 5: must be a table"),
            "{m}"
        );
        // an unknown key names its table's keys
        let text = BUILT_IN_PAPER.replace("mass_kg = 1026.68", "mass_kgg = 1026.68");
        let m = Scenario::parse(&text, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            m.starts_with("s.toml: unknown key `vehicle.mass_kgg` (allowed here: mass_kg, front_stiffness_n_per_m, front_damping_n_s_per_m, speed_m_per_s)"),
            "{m}"
        );
    }

    #[test]
    fn built_in_scenario_is_the_papers_case() {
        let s = Scenario::built_in();
        assert_eq!(s.name, "paper");
        assert_eq!(s.vehicle.front_structure(), Some((1026.68, 800000.0)));
        assert_eq!(s.vehicle.speed_m_per_s, 15.0);
        assert_eq!(s.occupant.torso_mass_kg, 46.06);
        assert_eq!(s.occupant.torso_length_m, 0.427);
        assert_eq!(s.occupant.head_mass_kg, 5.52);
        assert_eq!(s.occupant.head_length_m, 0.240);
        assert_eq!(s.occupant.hip_stiffness_n_m_per_rad, 380.0);
        assert_eq!(s.occupant.neck_stiffness_n_m_per_rad, 200.0);
        assert_eq!(s.initial, Initial::default());
        assert_eq!(s.gravity_m_per_s2, 9.81);
        assert_eq!(s.simulation.t_end_s, 0.1);
        assert_eq!(s.analytic.dt_s, DEFAULT_ANALYTIC_DT_S);
    }

    #[test]
    fn defaults_apply_to_omitted_optional_tables() {
        let text = BUILT_IN_PAPER
            .replace("[environment]\ngravity_m_per_s2 = 9.81\n", "")
            .replace("output_interval_s = 1e-4\n", "");
        let s = Scenario::parse(&text, Path::new("t.toml")).unwrap();
        assert_eq!(s.gravity_m_per_s2, DEFAULT_GRAVITY_M_PER_S2);
        assert_eq!(s.simulation.output_interval_s, DEFAULT_OUTPUT_INTERVAL_S);
    }

    #[test]
    fn integers_are_accepted_as_numbers() {
        let text = BUILT_IN_PAPER.replace(
            "front_stiffness_n_per_m = 800000.0",
            "front_stiffness_n_per_m = 800000",
        );
        let s = Scenario::parse(&text, Path::new("t.toml")).unwrap();
        assert_eq!(s.vehicle.front_structure(), Some((1026.68, 800000.0)));
    }

    fn with_tolerance(table: &str) -> Result<Scenario, ScenarioError> {
        Scenario::parse(
            &format!("{BUILT_IN_PAPER}\n[tolerance]\n{table}\n"),
            Path::new("t.toml"),
        )
    }

    #[test]
    fn regress_a_max_abs_entry_overrides_only_its_own_channel() {
        // once, naming head_a_g replaced the whole default list, and θ2 was
        // judged by 5e-4 of its peak instead of 2e-4 rad
        let s = with_tolerance("max_abs = { head_a_g = 0.5 }").unwrap();
        let bound = |name: &str| {
            s.tolerance
                .max_abs
                .iter()
                .find(|(c, _)| c == name)
                .map(|(_, v)| *v)
        };
        for (channel, v) in DEFAULT_MAX_ABS {
            assert_eq!(
                bound(channel.name()),
                Some(v),
                "{channel:?} keeps its default"
            );
        }
        assert_eq!(bound("head_a_g"), Some(0.5));
        assert_eq!(s.tolerance.max_abs.len(), DEFAULT_MAX_ABS.len() + 1);
        // overriding a default changes that one only
        let s = with_tolerance("max_abs = { theta2_rad = 1e-3 }").unwrap();
        assert_eq!(
            s.tolerance.max_abs,
            vec![
                ("x1_m".to_owned(), 1e-4),
                ("v1_m_per_s".to_owned(), 5e-3),
                ("theta2_rad".to_owned(), 1e-3),
                ("theta3_rad".to_owned(), 5e-4),
            ]
        );
    }

    #[test]
    fn allow_partial_defaults_to_false_and_must_be_a_bool() {
        assert!(!Scenario::built_in().tolerance.allow_partial);
        assert!(
            with_tolerance("allow_partial = true")
                .unwrap()
                .tolerance
                .allow_partial
        );
        let e = with_tolerance("allow_partial = 1").unwrap_err().to_string();
        assert!(e.contains("tolerance.allow_partial"), "{e}");
    }

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(reader::line_column("ab\ncd", 4), (2, 2));
        assert_eq!(reader::line_column("ab", 0), (1, 1));
    }
}
