//! The sweep's report: `report.html` (self-contained) and its SVG figures
//! under `figures/`, made from `runs.csv` and the summary alone (filled
//! into the [report model](crate::report::model), rendered by
//! [`crate::report::html`]), so that a
//! merge of shards writes the same bytes as the unsharded sweep. Nothing
//! in it depends on timing.
//!
//! - each figure of the runs against each parameter: a line for a
//!   one-parameter grid, a scatter otherwise;
//! - for every pair of grid parameters, a heat map per figure: its mean over
//!   the other parameters in each cell;
//! - a sensitivity table: per figure, the rank correlation (Spearman) of
//!   each parameter with it, and the parameter of largest |ρ|.
//!
//! Memory stays flat in the number of runs: the correlations and plots use
//! every ok run up to [`MAX_SAMPLE`] runs, and beyond that a pseudo-random
//! subset of about that many chosen by run index (the same in any shard
//! layout); scatter plots show at most about [`MAX_SCATTER`] points (a
//! one-parameter grid's line every sampled run, marked up to [`MAX_MARKED`]
//! points); heat maps accumulate every run, by cell.

use crate::io::{OutputError, write_atomic};
use crate::report::model::{self, Block, Cell, CellStatus, Document, DocumentKind, Section, Table};
use crate::sweep::rows::{
    ENGINE_PREFIX, ERROR, Figure, MESSAGE_COLUMN, OK, PASS_COLUMN, STATUS_COLUMN,
};
use crate::sweep::summary::SweepSummary;
use crate::sweep::{FIGURES_DIR, REPORT_FILE, RUNS_FILE, SweepError};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// Runs the correlations are computed on, at most (about).
pub const MAX_SAMPLE: u64 = 20_000;
/// Points of a scatter plot, at most (about).
pub const MAX_SCATTER: u64 = 1_500;
/// A line through more points than this is drawn without a marker at each:
/// beyond, markers 6 px wide on a 490 px axis merge into a band wider than
/// the line (and cost a figure most of its drawing time).
pub const MAX_MARKED: usize = 200;
/// A grid parameter with more values than this gets no heat map.
pub const MAX_HEAT_VALUES: usize = 100;
/// Failed runs listed in the report.
const LISTED_ERRORS: usize = 20;

/// Whether run `index` of `total` is in a subset of about `size` runs:
/// a hash of the index, not its position, so a grid's structure cannot
/// alias with the choice.
fn chosen(index: u64, total: u64, size: u64) -> bool {
    if total <= size {
        return true;
    }
    let mut z = index.wrapping_add(0x005E_ED0F_5EED);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (u128::from(z) * u128::from(total)) >> 64 < u128::from(size)
}

/// A numeric column of `runs.csv` the report shows.
struct Column {
    name: String,
    index: usize,
}

/// One heat map's accumulator: the mean of a figure per (a, b) cell.
struct Heat {
    a: usize,
    b: usize,
    figure: usize,
    sum: Vec<f64>,
    count: Vec<u64>,
}

/// A sampled ok run: its index, parameter values and figure values (in
/// the report's column order).
struct Sampled {
    run: u64,
    params: Vec<f64>,
    figures: Vec<Option<f64>>,
}

/// What one pass over `runs.csv` gathers.
struct Gathered {
    sample: Vec<Sampled>,
    heats: Vec<Heat>,
    ok: u64,
    error: u64,
    pass: (u64, u64),
    errors: Vec<(u64, String)>,
    /// Per FMVSS 208 criterion found in runs.csv (the primary solver's):
    /// its name, limit, unit, and over the ok runs how many are within,
    /// how many exceed, and the largest value.
    fmvss208: Vec<CriterionCount>,
    /// Whose figures the criteria are (`analytic` or `engine`).
    fmvss208_solver: &'static str,
}

/// One FMVSS 208 criterion over a sweep's ok runs.
struct CriterionCount {
    criterion: &'static str,
    limit: f64,
    unit: &'static str,
    column: usize,
    within: u64,
    exceeds: u64,
    largest: f64,
}

/// The runs.csv column of each FMVSS 208 criterion (named as in
/// [`CRITERIA`](crate::injury::body::CRITERIA)), its limit and unit.
const CRITERION_COLUMNS: [(f64, &str, &str); 6] = {
    use crate::injury::body::*;
    [
        (HIC15_LIMIT, "", "hic15"),
        (HIC36_LIMIT, "", "hic36"),
        (CHEST_A3MS_LIMIT_G, "g", "chest_a3ms_g"),
        (NECK_TENSION_LIMIT_N, "N", "neck_tension_max_n"),
        (NECK_COMPRESSION_LIMIT_N, "N", "neck_compression_max_n"),
        (NIJ_LIMIT, "", "nij"),
    ]
};

fn read_error(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Output(OutputError::new(
        path,
        std::io::Error::other(format!("cannot read it back for the report: {e}")),
    ))
}

/// What `occupant sweep` and `occupant merge` print: the counts, the rate,
/// the first failed runs, and where the outputs are.
pub fn printed(summary: &SweepSummary, folder: &Path, first_errors: &[(u64, String)]) -> String {
    let mut out = String::new();
    let part = match summary.shard {
        Some(s) => format!(
            " (shard {}/{}: {} of {} runs)",
            s.index, s.count, summary.runs_here, summary.runs
        ),
        None => format!(" ({} runs)", summary.runs),
    };
    let t = &summary.timing;
    let _ = writeln!(
        out,
        "sweep {}{part}: {} ok, {} error; {} run now in {:.2} s ({:.0} runs/s{})",
        summary.sweep,
        summary.ok,
        summary.error,
        t.runs_run,
        t.running_s,
        t.runs_per_s,
        t.jobs.map_or(String::new(), |j| format!(
            ", {j} job{}",
            if j == 1 { "" } else { "s" }
        ))
    );
    for (run, message) in first_errors {
        let _ = writeln!(out, "run {run} failed: {message}");
    }
    if summary.error as usize > first_errors.len() && !first_errors.is_empty() {
        let _ = writeln!(
            out,
            "… and {} more failed runs: see the status column of {RUNS_FILE}",
            summary.error as usize - first_errors.len()
        );
    }
    let _ = writeln!(out, "wrote {}", folder.display());
    out
}

/// Writes `report.html` and `figures/*.svg` into `folder` from its
/// `runs.csv`.
pub fn write(folder: &Path, summary: &SweepSummary) -> Result<(), SweepError> {
    let runs = folder.join(RUNS_FILE);
    let keys: Vec<String> = summary.parameters.iter().map(|p| p.key.clone()).collect();
    let mut reader = csv::ReaderBuilder::new()
        .from_path(&runs)
        .map_err(|e| read_error(&runs, e))?;
    let header = reader.headers().map_err(|e| read_error(&runs, e))?.clone();
    let find = |name: &str| header.iter().position(|h| h == name);
    let status = find(STATUS_COLUMN).ok_or_else(|| read_error(&runs, "no status column"))?;
    let message = find(MESSAGE_COLUMN).ok_or_else(|| read_error(&runs, "no message column"))?;
    let pass = find(PASS_COLUMN);
    // the primary solver's figures are plotted: the analytic solver's when
    // it ran, else the engine's; the sensitivity table has every figure
    let numeric = |prefix: &str| {
        Figure::ALL
            .iter()
            .filter(|f| f.numeric())
            .filter_map(|f| {
                let name = format!("{prefix}{}", f.name());
                find(&name).map(|index| Column { name, index })
            })
            .collect::<Vec<_>>()
    };
    let mut columns = numeric("");
    let plotted = if columns.is_empty() {
        columns = numeric(ENGINE_PREFIX);
        columns.len()
    } else {
        let n = columns.len();
        columns.extend(numeric(ENGINE_PREFIX));
        n
    };
    let grid: Option<Vec<Vec<f64>>> = summary
        .parameters
        .iter()
        .map(|p| p.values.clone())
        .collect::<Option<Vec<_>>>()
        .filter(|_| summary.design == "grid");
    let mut heats = Vec::new();
    if let Some(values) = &grid {
        for a in 0..values.len() {
            for b in a + 1..values.len() {
                if values[a].len() <= MAX_HEAT_VALUES && values[b].len() <= MAX_HEAT_VALUES {
                    for figure in 0..plotted {
                        let cells = values[a].len() * values[b].len();
                        heats.push(Heat {
                            a,
                            b,
                            figure,
                            sum: vec![0.0; cells],
                            count: vec![0; cells],
                        });
                    }
                }
            }
        }
    }
    // the criteria of the primary solver, as its figures are plotted
    let analytic_ran = find(Figure::Hic15.name()).is_some();
    let prefix = if analytic_ran { "" } else { ENGINE_PREFIX };
    let fmvss208 = crate::injury::body::CRITERIA
        .iter()
        .zip(CRITERION_COLUMNS)
        .filter_map(|(&criterion, (limit, unit, name))| {
            find(&format!("{prefix}{name}")).map(|column| CriterionCount {
                criterion,
                limit,
                unit,
                column,
                within: 0,
                exceeds: 0,
                largest: f64::NEG_INFINITY,
            })
        })
        .collect();
    let mut g = Gathered {
        sample: Vec::new(),
        heats,
        ok: 0,
        error: 0,
        pass: (0, 0),
        errors: Vec::new(),
        fmvss208,
        fmvss208_solver: if analytic_ran { "analytic" } else { "engine" },
    };
    let total = summary.runs;
    let mut record = csv::StringRecord::new();
    while reader
        .read_record(&mut record)
        .map_err(|e| read_error(&runs, e))?
    {
        let index: u64 = record[0].parse().map_err(|e| read_error(&runs, e))?;
        if &record[status] == ERROR {
            g.error += 1;
            if g.errors.len() < LISTED_ERRORS {
                g.errors.push((index, record[message].to_owned()));
            }
            continue;
        }
        if &record[status] != OK {
            return Err(read_error(&runs, format!("status {:?}", &record[status])));
        }
        g.ok += 1;
        if let Some(p) = pass {
            match &record[p] {
                "true" => g.pass = (g.pass.0 + 1, g.pass.1 + 1),
                "false" => g.pass.1 += 1,
                _ => {}
            }
        }
        for c in &mut g.fmvss208 {
            if let Ok(v) = record[c.column].parse::<f64>() {
                if v <= c.limit {
                    c.within += 1;
                } else {
                    c.exceeds += 1;
                }
                c.largest = c.largest.max(v);
            }
        }
        let figures: Vec<Option<f64>> = columns
            .iter()
            .map(|c| record[c.index].parse::<f64>().ok())
            .collect();
        if let Some(values) = &grid {
            // the cell of each grid parameter, from the run index
            let mut rest = index;
            let mut digit = vec![0usize; values.len()];
            for (p, vs) in values.iter().enumerate().rev() {
                digit[p] = (rest % vs.len() as u64) as usize;
                rest /= vs.len() as u64;
            }
            for h in &mut g.heats {
                if let Some(v) = figures[h.figure] {
                    let cell = digit[h.a] * values[h.b].len() + digit[h.b];
                    h.sum[cell] += v;
                    h.count[cell] += 1;
                }
            }
        }
        if chosen(index, total, MAX_SAMPLE) {
            let params = (0..keys.len())
                .map(|p| record[1 + p].parse::<f64>().unwrap_or(f64::NAN))
                .collect();
            g.sample.push(Sampled {
                run: index,
                params,
                figures,
            });
        }
    }

    let dir = folder.join(FIGURES_DIR);
    clear_figures(&dir)?;
    let one_parameter_grid = grid.is_some() && keys.len() == 1;
    // the figures to draw, in the report's order: each figure against each
    // parameter, then the heat maps
    let mut drawn: Vec<Drawn> = Vec::new();
    for f in 0..plotted {
        if g.sample.iter().any(|s| s.figures[f].is_some()) {
            drawn.extend((0..keys.len()).map(|p| Drawn::Against(f, p)));
        }
    }
    if grid.is_some() {
        drawn.extend(
            (0..g.heats.len())
                .filter(|&h| g.heats[h].count.iter().any(|c| *c != 0))
                .map(Drawn::Heat),
        );
    }
    // drawn in parallel on the sweep's threads (`--jobs`): at 2 000 runs
    // the 21 scatter plots were most of the time after the last run
    let draw = |d: &Drawn| -> Result<(String, String), SweepError> {
        match *d {
            Drawn::Against(f, p) => {
                let (column, key) = (&columns[f], &keys[p]);
                let mut points: Vec<(f64, f64)> = g
                    .sample
                    .iter()
                    .filter(|s| one_parameter_grid || chosen(s.run, total, MAX_SCATTER))
                    .filter_map(|s| s.figures[f].map(|y| (s.params[p], y)))
                    .collect();
                if one_parameter_grid {
                    points.sort_by(|a, b| a.0.total_cmp(&b.0));
                }
                let title = format!("{} against {key}", column.name);
                let svg = xy_figure(&title, key, &column.name, &points, one_parameter_grid)
                    .map_err(|e| figure_error(&dir, &title, e))?;
                Ok((format!("{}_vs_{key}", column.name), svg))
            }
            Drawn::Heat(h) => {
                let (h, values) = (&g.heats[h], grid.as_ref().expect("heat maps of a grid"));
                let name = &columns[h.figure].name;
                let title = format!("{name}: mean over the other parameters");
                let svg = heat_figure(
                    &title,
                    (&keys[h.a], &values[h.a]),
                    (&keys[h.b], &values[h.b]),
                    h,
                )
                .map_err(|e| figure_error(&dir, &title, e))?;
                Ok((format!("heat_{name}_{}_x_{}", keys[h.a], keys[h.b]), svg))
            }
        }
    };
    let mut svgs: Vec<(String, String)> = {
        use rayon::prelude::*;
        // every figure drawn, then the first failure in the report's order
        // (the same message whatever the threads' timing)
        let drawn: Vec<_> = drawn.par_iter().map(draw).collect();
        drawn.into_iter().collect::<Result<_, _>>()?
    };
    // one file per figure, whatever the keys: `panel.a b.dx_m` and
    // `panel.a_b.dx_m` must not share one (stems as the channels' are)
    let stems = crate::report::escape::file_stems_within(
        &svgs.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
        MAX_FIGURE_STEM,
    );
    for ((name, _), stem) in svgs.iter_mut().zip(stems) {
        *name = format!("{stem}.svg");
    }
    let sensitivity = sensitivity(&keys, &columns, &g.sample);
    let html =
        crate::report::html::render(&document(summary, &g, &keys, &columns, &sensitivity, &svgs));
    if !svgs.is_empty() {
        std::fs::create_dir_all(&dir).map_err(|e| OutputError::new(&dir, e))?;
    }
    for (name, svg) in &svgs {
        write_atomic(&dir.join(name), svg.as_bytes())?;
    }
    write_atomic(&folder.join(REPORT_FILE), html.as_bytes())?;
    Ok(())
}

/// One figure of the report: figure column `.0` against parameter `.1`,
/// or the heat map `.0` of the gathered ones.
enum Drawn {
    Against(usize, usize),
    Heat(usize),
}

fn figure_error(dir: &Path, title: &str, e: String) -> SweepError {
    SweepError::Output(OutputError::new(
        dir,
        std::io::Error::other(format!("{title}: {e}")),
    ))
}

/// Removes the SVGs of an earlier report, so the folder holds this one's.
fn clear_figures(dir: &Path) -> Result<(), SweepError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|x| x == "svg") {
            std::fs::remove_file(&path).map_err(|e| OutputError::new(&path, e))?;
        }
    }
    Ok(())
}

/// The longest figure file stem kept whole \[bytes\]: a heat map's name
/// holds a figure and two keys of up to 128 characters; far below the 255
/// bytes of a file name.
const MAX_FIGURE_STEM: usize = 200;

/// Ranks from 1, ties at their mean rank.
pub fn ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b)));
    let mut ranks = vec![0.0; values.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && values[order[j + 1]] == values[order[i]] {
            j += 1;
        }
        let mean = (i + j) as f64 / 2.0 + 1.0;
        for &k in &order[i..=j] {
            ranks[k] = mean;
        }
        i = j + 1;
    }
    ranks
}

/// Spearman's ρ: Pearson's correlation of the ranks; `None` when either
/// side is constant or fewer than 3 pairs.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() < 3 || x.len() != y.len() {
        return None;
    }
    let (rx, ry) = (ranks(x), ranks(y));
    let n = rx.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// Per figure: ρ of each parameter, and the most influential one.
struct Sensitivity {
    figure: String,
    rho: Vec<Option<f64>>,
    top: Option<usize>,
    runs: usize,
}

fn sensitivity(keys: &[String], columns: &[Column], sample: &[Sampled]) -> Vec<Sensitivity> {
    columns
        .iter()
        .enumerate()
        .map(|(f, c)| {
            let rows: Vec<&Sampled> = sample.iter().filter(|s| s.figures[f].is_some()).collect();
            let y: Vec<f64> = rows
                .iter()
                .map(|s| s.figures[f].unwrap_or(f64::NAN))
                .collect();
            let rho: Vec<Option<f64>> = (0..keys.len())
                .map(|p| {
                    let x: Vec<f64> = rows.iter().map(|s| s.params[p]).collect();
                    spearman(&x, &y)
                })
                .collect();
            let top = rho
                .iter()
                .enumerate()
                .filter_map(|(p, r)| r.map(|r| (p, r.abs())))
                .fold(None, |best: Option<(usize, f64)>, (p, r)| match best {
                    Some((_, b)) if b >= r => best,
                    _ => Some((p, r)),
                })
                .map(|(p, _)| p);
            Sensitivity {
                figure: c.name.clone(),
                rho,
                top,
                runs: rows.len(),
            }
        })
        .collect()
}

/// A number to 4 significant digits, for heat maps.
fn short(x: f64) -> String {
    let m = x.abs();
    if m == 0.0 || !m.is_finite() {
        return format!("{x}");
    }
    if !(1e-3..1e4).contains(&m) {
        return format!("{x:.3e}");
    }
    let decimals = (3 - m.log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// A number for the report's tables.
fn show(x: f64) -> String {
    let m = x.abs();
    if m == 0.0 {
        "0".to_owned()
    } else if (1e-3..1e5).contains(&m) {
        let s = format!("{x:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        format!("{x:.3e}")
    }
}

/// The sweep's report as the report model: the runs, the headline, the
/// parameters, the sensitivity, the failed runs and the figures.
fn document(
    summary: &SweepSummary,
    g: &Gathered,
    keys: &[String],
    columns: &[Column],
    sensitivity: &[Sensitivity],
    svgs: &[(String, String)],
) -> Document {
    let mut blocks = vec![Block::Paragraph(model::Text::plain(format!(
        "Base scenario {}; solvers: {}; design: {}{}; {} runs: {} ok, {} error{}.",
        summary.base,
        summary.solvers,
        summary.design,
        match (summary.samples, summary.seed) {
            (Some(n), Some(seed)) => format!(" ({n} samples, seed {seed})"),
            _ => String::new(),
        },
        g.ok + g.error,
        g.ok,
        g.error,
        if g.pass.1 > 0 {
            format!(
                "; the engine within the base scenario's [tolerance] in {} of {}",
                g.pass.0, g.pass.1
            )
        } else {
            String::new()
        }
    )))];
    // the headline: what drives the HIC (or, without a contact law, the
    // closing speed at the contact)
    let found = |names: &[&str]| -> Vec<&Sensitivity> {
        sensitivity
            .iter()
            .filter(|s| names.contains(&s.figure.as_str()) && s.top.is_some())
            .collect()
    };
    let mut headlines = found(&["hic15", "hic36"]);
    if headlines.is_empty() {
        headlines = found(&["closing_speed_m_per_s", "engine_closing_speed_m_per_s"]);
    }
    for s in headlines {
        if let Some(p) = s.top {
            blocks.push(Block::Headline(
                model::Text::default()
                    .strong(s.figure.as_str())
                    .and(" is driven most by ")
                    .strong(keys[p].as_str())
                    .and(format!(
                        " (Spearman ρ = {:.3} over {} runs).",
                        s.rho[p].unwrap_or(f64::NAN),
                        s.runs
                    )),
            ));
        }
    }
    let mut sections = Vec::new();
    let section = |heading: &str, blocks: Vec<Block>| Section {
        heading: heading.to_owned(),
        status: None,
        id: None,
        blocks,
    };

    let parameters = summary
        .parameters
        .iter()
        .map(|p| {
            let values = match (&p.values, p.from, p.to) {
                (Some(v), _, _) if v.len() <= 12 => {
                    v.iter().map(|x| show(*x)).collect::<Vec<_>>().join(", ")
                }
                (Some(v), _, _) => format!(
                    "{} values from {} to {}",
                    v.len(),
                    show(v[0]),
                    show(v[v.len() - 1])
                ),
                (None, Some(a), Some(b)) => format!(
                    "{} to {} ({})",
                    show(a),
                    show(b),
                    p.spacing.as_deref().unwrap_or("linear")
                ),
                _ => String::new(),
            };
            vec![Cell::new(p.key.as_str()).left(), Cell::new(values).left()]
        })
        .collect();
    sections.push(section(
        "Parameters",
        vec![Block::Table(Table {
            header: vec!["key".to_owned(), "values".to_owned()],
            rows: parameters,
        })],
    ));

    if !g.fmvss208.is_empty() {
        let rows = g
            .fmvss208
            .iter()
            .map(|c| {
                let unit = if c.unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}", c.unit)
                };
                vec![
                    Cell::new(c.criterion).left(),
                    Cell::new(format!("{}{unit}", show(c.limit))),
                    Cell::new(c.within.to_string()),
                    Cell::new(c.exceeds.to_string()),
                    Cell::new(if c.within + c.exceeds > 0 {
                        show(c.largest)
                    } else {
                        "–".to_owned()
                    }),
                ]
            })
            .collect();
        sections.push(section(
            "FMVSS 208 criteria",
            vec![
                Block::Paragraph(model::Text::plain(format!(
                    "The model occupant's figures ({} solver) against the FMVSS 208 limits, over the ok runs: what the occupant would be judged by, not the solvers' agreement (that is the [tolerance] count above).",
                    g.fmvss208_solver
                ))),
                Block::Table(Table {
                    header: ["criterion", "limit", "runs within", "runs exceeding", "largest"]
                        .map(str::to_owned)
                        .to_vec(),
                    rows,
                }),
            ],
        ));
    }

    let mut header = vec!["figure".to_owned()];
    header.extend(keys.iter().cloned());
    header.extend(["most influential".to_owned(), "runs".to_owned()]);
    let rows = sensitivity
        .iter()
        .map(|s| {
            let mut row = vec![Cell::new(s.figure.as_str()).left()];
            for (p, r) in s.rho.iter().enumerate() {
                row.push(match r {
                    Some(r) if s.top == Some(p) => {
                        Cell::new(format!("{r:.3}")).marked(CellStatus::Top)
                    }
                    Some(r) => Cell::new(format!("{r:.3}")),
                    None => Cell::new("–"),
                });
            }
            row.push(Cell::new(s.top.map_or("–", |p| keys[p].as_str())).left());
            row.push(Cell::new(s.runs.to_string()));
            row
        })
        .collect();
    sections.push(section(
        "Sensitivity",
        vec![
            Block::Paragraph(model::Text::plain(format!(
                "Spearman's rank correlation of each parameter with each figure, over {} ok runs{}. The most influential parameter (largest |ρ|) is highlighted.",
                g.sample.len(),
                if (g.sample.len() as u64) < g.ok {
                    format!(
                        " (a pseudo-random subset of the {} ok runs, chosen by run index)",
                        g.ok
                    )
                } else {
                    String::new()
                }
            ))),
            Block::Table(Table { header, rows }),
        ],
    ));

    if !g.errors.is_empty() {
        sections.push(section(
            "Failed runs",
            vec![
                Block::Paragraph(model::Text::plain(format!(
                    "{} runs failed; the first {} are listed.",
                    g.error,
                    g.errors.len()
                ))),
                Block::Table(Table {
                    header: vec!["run".to_owned(), "message".to_owned()],
                    rows: g
                        .errors
                        .iter()
                        .map(|(run, message)| {
                            vec![
                                Cell::new(run.to_string()),
                                Cell::new(message.as_str()).left(),
                            ]
                        })
                        .collect(),
                }),
            ],
        ));
    }

    let mut figures = Vec::new();
    if columns.is_empty() || svgs.is_empty() {
        figures.push(Block::Paragraph(model::Text::plain(
            "No ok run: nothing to plot.",
        )));
    }
    for (name, svg) in svgs {
        figures.push(Block::Figure(model::Figure {
            file: format!("{FIGURES_DIR}/{name}"),
            caption: name.clone(),
            body: model::FigureBody::Svg(svg.clone()),
        }));
    }
    sections.push(section("Figures", figures));

    Document {
        title: format!("occupant sweep {}", summary.sweep),
        heading: format!("Sweep {}", summary.sweep),
        kind: DocumentKind::Sweep,
        blocks,
        sections,
        closing: Vec::new(),
    }
}

/// A tick label: plain decimals at moderate magnitudes, else scientific.
fn tick(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span {
        return "0".to_owned();
    }
    if (1e-2..1e4).contains(&v.abs()) {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        format!("{v:.2e}")
    }
}

/// The range of some values, widened when they are all equal.
fn span(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return None;
    }
    if hi > lo {
        let pad = 0.05 * (hi - lo);
        Some((lo - pad, hi + pad))
    } else {
        let pad = lo.abs().max(1e-12) * 0.1;
        Some((lo - pad, hi + pad))
    }
}

const BLUE: RGBColor = RGBColor(20, 60, 170);

/// A figure against a parameter: a line through sorted points, or a
/// scatter.
fn xy_figure(
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(f64, f64)],
    line: bool,
) -> Result<String, String> {
    let (x0, x1) = span(points.iter().map(|p| p.0)).ok_or("no data to plot")?;
    let (y0, y1) = span(points.iter().map(|p| p.1)).ok_or("no data to plot")?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (560, 360)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let mut c = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 14))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        let (sx, sy) = (x1 - x0, y1 - y0);
        let xl = move |v: &f64| tick(*v, sx);
        let yl = move |v: &f64| tick(*v, sy);
        c.configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(&xl)
            .y_label_formatter(&yl)
            .draw()
            .map_err(e)?;
        if line {
            c.draw_series(LineSeries::new(
                points.iter().copied(),
                BLUE.stroke_width(2),
            ))
            .map_err(e)?;
        }
        if !line || points.len() <= MAX_MARKED {
            c.draw_series(
                points
                    .iter()
                    .map(|&p| Circle::new(p, if line { 3 } else { 2 }, BLUE.mix(0.6).filled())),
            )
            .map_err(e)?;
        }
        root.present().map_err(e)?;
    }
    Ok(text)
}

/// Viridis-like colour of t ∈ \[0, 1\].
fn colour(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The mean of a figure per cell of two grid parameters, with its colour
/// scale in the caption.
fn heat_figure(
    title: &str,
    (a_key, a_values): (&str, &[f64]),
    (b_key, b_values): (&str, &[f64]),
    h: &Heat,
) -> Result<String, String> {
    let means: Vec<Option<f64>> = h
        .sum
        .iter()
        .zip(&h.count)
        .map(|(s, c)| (*c > 0).then(|| s / *c as f64))
        .collect();
    let (lo, hi) = means
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let (na, nb) = (a_values.len(), b_values.len());
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (560, 400)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let caption = format!(
            "{title}: {} (dark) to {} (light)",
            tick(lo, hi - lo),
            tick(hi, hi - lo)
        );
        let mut c = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 13))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..nb as f64, 0.0..na as f64)
            .map_err(e)?;
        let a_label = |v: &f64| {
            let i = v.floor() as usize;
            if (*v - i as f64 - 0.5).abs() < 1e-9 && i < na {
                tick(a_values[i], 1.0)
            } else {
                String::new()
            }
        };
        let b_label = |v: &f64| {
            let i = v.floor() as usize;
            if (*v - i as f64 - 0.5).abs() < 1e-9 && i < nb {
                tick(b_values[i], 1.0)
            } else {
                String::new()
            }
        };
        c.configure_mesh()
            .disable_mesh()
            .x_desc(b_key)
            .y_desc(a_key)
            .x_labels(2 * nb + 1)
            .y_labels(2 * na + 1)
            .x_label_formatter(&b_label)
            .y_label_formatter(&a_label)
            .draw()
            .map_err(e)?;
        c.draw_series(
            (0..na)
                .flat_map(|i| (0..nb).map(move |j| (i, j)))
                .filter_map(|(i, j)| {
                    means[i * nb + j].map(|m| {
                        let t = if hi > lo { (m - lo) / (hi - lo) } else { 0.5 };
                        Rectangle::new(
                            [(j as f64, i as f64), (j as f64 + 1.0, i as f64 + 1.0)],
                            colour(t).filled(),
                        )
                    })
                }),
        )
        .map_err(e)?;
        // the mean in each cell, while the cells are few enough to read
        if na * nb <= MAX_LABELLED_CELLS {
            let labels = (0..na)
                .flat_map(|i| (0..nb).map(move |j| (i, j)))
                .filter_map(|(i, j)| {
                    means[i * nb + j].map(|m| {
                        let t = if hi > lo { (m - lo) / (hi - lo) } else { 0.5 };
                        let ink = if t > 0.6 { BLACK } else { WHITE };
                        let style = ("sans-serif", 12).into_font().color(&ink).pos(
                            plotters::style::text_anchor::Pos::new(
                                plotters::style::text_anchor::HPos::Center,
                                plotters::style::text_anchor::VPos::Center,
                            ),
                        );
                        Text::new(short(m), (j as f64 + 0.5, i as f64 + 0.5), style)
                    })
                });
            c.draw_series(labels).map_err(e)?;
        }
        root.present().map_err(e)?;
    }
    Ok(text)
}

/// Heat maps with at most this many cells carry their values.
const MAX_LABELLED_CELLS: usize = 64;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spearman_of_a_monotone_relation_is_one_and_of_its_reverse_minus_one() {
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|v| v.powi(3) + 2.0).collect();
        assert_eq!(spearman(&x, &y), Some(1.0));
        let z: Vec<f64> = x.iter().map(|v| (-v).exp()).collect();
        assert_eq!(spearman(&x, &z), Some(-1.0));
        assert_eq!(spearman(&x, &[1.0; 10]), None, "a constant has no ranks");
    }

    #[test]
    fn spearman_matches_the_textbook_example() {
        // IQ against hours of TV per week (the Wikipedia example): ρ = −29/165
        let iq = [
            106.0, 100.0, 86.0, 101.0, 99.0, 103.0, 97.0, 113.0, 112.0, 110.0,
        ];
        let tv = [7.0, 27.0, 2.0, 50.0, 28.0, 29.0, 20.0, 12.0, 6.0, 17.0];
        let rho = spearman(&iq, &tv).unwrap();
        assert!((rho - (-29.0 / 165.0)).abs() < 1e-12, "ρ = {rho}");
    }

    #[test]
    fn ties_share_their_mean_rank() {
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), vec![3.5, 1.0, 3.5, 2.0]);
    }

    #[test]
    fn the_subset_is_about_its_size_and_the_same_for_every_layout() {
        let total = 1_000_000;
        let n = (0..total).filter(|i| chosen(*i, total, MAX_SAMPLE)).count() as f64;
        let want = MAX_SAMPLE as f64;
        assert!(
            (n - want).abs() < 5.0 * want.sqrt(),
            "{n} chosen of {total}"
        );
        assert!(
            (0..100).all(|i| chosen(i, 100, MAX_SAMPLE)),
            "small sweeps: every run"
        );
    }
}
