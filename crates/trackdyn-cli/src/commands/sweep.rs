//! `trackdyn sweep`: a parameter study as one command. The points run in
//! parallel; finished points are committed to the output folder as a
//! whole result set every few seconds (`--checkpoint-s`), so an
//! interrupted sweep leaves a table of every finished point marked
//! partial, and `--resume` runs only the missing ones.

use super::{load, result_set, seed_json, title};
use crate::Source;
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;
use std::io::IsTerminal;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::{Duration, Instant};
use trackdyn::analysis::sweep::{
    self, design::Design, Cell, ColumnKind, Metric, Point, PointAnalysis, PointResult, PointStatus,
    SweepOptions, SweepSpec, SweepTable,
};
use trackdyn::analysis::{Cancel, NoProgress};
use trackdyn::scenario::Loaded;

/// What `trackdyn sweep` was asked.
pub struct SweepArgs {
    /// `NAME=VALUES` parameters.
    pub params: Vec<String>,
    /// `KEY=EXPRESSION` derived keys.
    pub derive: Vec<String>,
    /// Design text (`grid`, `zip`, `lhs:N`, `sobol:N`).
    pub design: String,
    /// Seed of a sampled design.
    pub seed: Option<u64>,
    /// The analysis at every point and its options.
    pub analysis: PointAnalysis,
    /// Channels in the table.
    pub channels: Vec<String>,
    /// Start of each run left out of its statistics (s).
    pub skip_s: f64,
    /// Finish a sweep in `out` instead of starting anew.
    pub resume: bool,
    /// Seconds between commits of the partial table.
    pub checkpoint_s: f64,
    /// Print the points and stop.
    pub list: bool,
    /// Track period for the resonance map (m), with `--analysis modes`.
    pub period_m: Option<f64>,
    /// Write each point's time histories (`points/NNNN/series.csv`).
    pub keep_series: bool,
    /// Metrics to plot against a parameter (and as heat maps).
    pub plot: Vec<String>,
    /// The plots' x parameter (default: the first numeric one).
    pub plot_x: Option<String>,
    /// The plots' curve parameter (default: the next numeric one).
    pub plot_group: Option<String>,
}

/// `trackdyn sweep`.
pub fn sweep(source: &Source, out: &Path, a: &SweepArgs) -> Result<()> {
    let base = load(source)?;
    if !(a.checkpoint_s >= 0.0 && a.checkpoint_s.is_finite()) {
        bail!(
            "--checkpoint-s must be a finite time >= 0 s, got {}",
            a.checkpoint_s
        );
    }
    trackdyn::analysis::check_skip(a.skip_s, &base.scenario.simulation)?;
    let design = Design::parse(&a.design, a.seed)?;
    let spec = SweepSpec::parse(&a.params, &a.derive, design)?;
    let points = spec.plan(&base)?;
    if a.list {
        for p in &points {
            println!("{:>6}  {}", p.index, p.as_overrides().join("  "));
        }
        return Ok(());
    }
    if a.keep_series
        && !matches!(
            a.analysis,
            PointAnalysis::Run | PointAnalysis::Loads(_) | PointAnalysis::Fatigue(_)
        )
    {
        bail!("--keep series: only `--analysis run`, `loads` and `fatigue` have time histories to keep");
    }
    let opts = SweepOptions {
        analysis: a.analysis.clone(),
        channels: a.channels.clone(),
        skip_s: a.skip_s,
        keep_series: a.keep_series,
    };
    let identity = identity(&base, &spec, &opts);
    let mut results: Vec<PointResult> = if a.resume {
        resumed(out, &identity, &spec)?
    } else {
        Vec::new()
    };
    let done_before: std::collections::HashSet<usize> = results.iter().map(|r| r.index).collect();
    let bar = bar(points.len() as u64, done_before.len() as u64);
    let mut failed = results
        .iter()
        .filter(|r| r.status == PointStatus::Failed)
        .count();
    bar.set_message(format!("{failed} failed"));
    crate::SWEEP_GRACEFUL.store(true, Ordering::SeqCst);
    let cancel = Cancel::new(&crate::SWEEP_CANCEL);
    let (tx, rx) = mpsc::channel::<PointResult>();
    let interval = Duration::from_secs_f64(a.checkpoint_s);
    let mut last = Instant::now();
    let mut dirty = false;
    let outcome = std::thread::scope(
        |s| -> Result<Result<(), trackdyn::analysis::AnalysisError>> {
            let worker = s.spawn(|| {
                let tx = tx;
                sweep::sweep(
                    &base,
                    &points,
                    &|i| !done_before.contains(&i),
                    &opts,
                    &NoProgress,
                    cancel,
                    &|r| {
                        let _ = tx.send(r);
                    },
                )
            });
            loop {
                match rx.recv_timeout(Duration::from_millis(100)) {
                    Ok(r) => {
                        if r.status == PointStatus::Failed {
                            failed += 1;
                            bar.set_message(format!("{failed} failed"));
                        }
                        bar.inc(1);
                        results.push(r);
                        dirty = true;
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                    Err(mpsc::RecvTimeoutError::Disconnected) => break,
                }
                if dirty && last.elapsed() >= interval {
                    write_set(
                        false,
                        out,
                        &base,
                        &spec,
                        &points,
                        &mut results,
                        &identity,
                        a,
                    )?;
                    last = Instant::now();
                    dirty = false;
                }
            }
            worker
                .join()
                .map_err(|_| anyhow::anyhow!("the sweep's worker thread panicked"))
        },
    )?;
    bar.finish_and_clear();
    write_set(true, out, &base, &spec, &points, &mut results, &identity, a)?;
    let n_failed = results
        .iter()
        .filter(|r| r.status == PointStatus::Failed)
        .count();
    let n_flagged = results
        .iter()
        .filter(|r| r.status == PointStatus::Flagged)
        .count();
    let complete = results.len() == points.len();
    eprintln!(
        "{}: {} of {} points ({} run now, {} flagged, {} failed){} -> {}",
        title(&base),
        results.len(),
        points.len(),
        results.len() - done_before.len(),
        n_flagged,
        n_failed,
        if complete {
            ""
        } else {
            ", partial: `--resume` finishes it"
        },
        out.display()
    );
    match outcome {
        Err(trackdyn::analysis::AnalysisError::Cancelled) => {
            let sig = crate::SWEEP_SIGNAL.load(Ordering::SeqCst);
            std::process::exit(128 + if sig > 0 { sig } else { 2 });
        }
        r => Ok(r?),
    }
}

fn bar(total: u64, done: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    b.set_style(
        ProgressStyle::with_template(
            "{spinner} sweep [{bar:40}] {pos}/{len} points, {msg} {elapsed_precise} eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    b.set_position(done);
    b
}

/// What makes two sweeps the same: the resolved scenario, the parameters,
/// derived keys, design and analysis (SHA-256 of their description).
fn identity(base: &Loaded, spec: &SweepSpec, opts: &SweepOptions) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = write!(s, "{}|{:?}|", base.hash(), spec.design);
    for p in &spec.parameters {
        let _ = write!(s, "{}={}|", p.name, p.text);
    }
    for d in &spec.derived {
        let _ = write!(s, "{}:={}|", d.key, d.text);
    }
    let _ = write!(s, "{:?}|{:?}|{}", opts.analysis, opts.channels, opts.skip_s);
    trackdyn::scenario::sha256_hex(s.as_bytes())
}

#[allow(clippy::too_many_arguments)]
fn write_set(
    last: bool,
    out: &Path,
    base: &Loaded,
    spec: &SweepSpec,
    points: &[Point],
    results: &mut [PointResult],
    identity: &str,
    a: &SweepArgs,
) -> Result<()> {
    let table = sweep::table(spec, points, results);
    let set = result_set(out)?;
    let dir = set.dir();
    write_table_csv(&dir.join("table.csv"), &table)?;
    let mut written = vec!["table.csv".to_string()];
    if a.keep_series {
        keep_series(out, dir, points.len(), results)?;
        written.push("points/".into());
    }
    let done: std::collections::HashSet<usize> = results.iter().map(|r| r.index).collect();
    let missing: Vec<usize> = points
        .iter()
        .map(|p| p.index)
        .filter(|i| !done.contains(i))
        .collect();
    let count = |s: PointStatus| results.iter().filter(|r| r.status == s).count();
    let mut crossings = serde_json::Value::Null;
    if let (
        Some(period),
        PointAnalysis::Modes {
            period: Some((_, h)),
            ..
        },
    ) = (a.period_m, &a.analysis)
    {
        let c = sweep::campbell::crossings(&table, period, *h);
        write_table_csv(
            &dir.join("crossings.csv"),
            &sweep::campbell::crossings_table(&c),
        )?;
        written.push("crossings.csv".into());
        crossings = json!({ "period_m": period, "harmonics": h, "count": c.len() });
    }
    #[cfg(feature = "parquet")]
    {
        trackdyn_io::parquet::write_table_parquet(&dir.join("table.parquet"), &io_table(&table)?)?;
        written.push("table.parquet".into());
    }
    if last {
        written.extend(figures(dir, base, spec, &table, a)?);
    }
    let meta = json!({
        "trackdyn_version": env!("CARGO_PKG_VERSION"),
        "scenario": {
            "file": base.file,
            "name": base.scenario.scenario.name,
            "sha256": base.hash(),
        },
        "seed": seed_json(base),
        "sweep": {
            "identity_sha256": identity,
            "parameters": spec.parameters.iter().map(|p| json!({"name": p.name, "values": p.text, "sets_key": p.is_key()})).collect::<Vec<_>>(),
            "derived": spec.derived.iter().map(|d| json!({"key": d.key, "expression": d.text})).collect::<Vec<_>>(),
            "design": a.design,
            "design_seed": match spec.design {
                Design::LatinHypercube { seed, .. } => json!(seed),
                Design::Sobol { seed, .. } => json!(seed),
                _ => serde_json::Value::Null,
            },
            "analysis": a.analysis.name(),
            "channels": a.channels,
            "statistics_skip_s": a.skip_s,
        },
        "complete": missing.is_empty(),
        "points": {
            "total": points.len(),
            "finished": results.len(),
            "ok": count(PointStatus::Ok),
            "flagged": count(PointStatus::Flagged),
            "failed": count(PointStatus::Failed),
            "missing": missing,
        },
        "resonance_map": crossings,
        "columns": table.columns.iter().map(|c| json!({
            "name": c.name, "unit": c.unit, "kind": io_kind(c.kind).as_str(), "description": c.description,
        })).collect::<Vec<_>>(),
        "files": written,
    });
    trackdyn_io::json::write_json_pretty(&dir.join("sweep.json"), &meta)?;
    set.commit()?;
    Ok(())
}

/// Values of a numeric column (`None` where missing or not a number).
fn numbers(t: &SweepTable, j: usize) -> Vec<Option<f64>> {
    t.rows.iter().map(|r| r[j].as_f64()).collect()
}

/// The figures of `--plot` (a curve family per metric set against the x
/// parameter, one curve per value of the group parameter, the other
/// parameters at their first value; a heat map per metric over x and the
/// group) and the resonance map of `--period-m`. A metric the table lacks
/// is reported and skipped: the results are already computed.
fn figures(
    dir: &Path,
    base: &Loaded,
    spec: &SweepSpec,
    t: &SweepTable,
    a: &SweepArgs,
) -> Result<Vec<String>> {
    use trackdyn_io::study_plot as sp;
    let mut written = Vec::new();
    let status: Vec<sp::PointStatus> = t
        .rows
        .iter()
        .map(|r| match &r[1] {
            Cell::Text(s) => sp::PointStatus::parse(s).unwrap_or(sp::PointStatus::Failed),
            _ => sp::PointStatus::Failed,
        })
        .collect();
    let col = |name: &str| t.columns.iter().position(|c| c.name == name);
    let numeric = |j: usize| matches!(t.columns[j].kind, ColumnKind::Float | ColumnKind::Int);
    if !a.plot.is_empty() {
        let params: Vec<usize> = spec
            .parameters
            .iter()
            .filter_map(|p| col(&p.name))
            .collect();
        let pick = |asked: &Option<String>, skip: Option<usize>| -> Result<Option<usize>> {
            match asked {
                Some(n) => match col(n).filter(|&j| params.contains(&j) && numeric(j)) {
                    Some(j) => Ok(Some(j)),
                    None => bail!("--plot: `{n}` is not a numeric parameter of the sweep"),
                },
                None => Ok(params
                    .iter()
                    .copied()
                    .find(|&j| numeric(j) && Some(j) != skip)),
            }
        };
        let Some(x) = pick(&a.plot_x, None)? else {
            bail!("--plot needs a numeric parameter for the x axis");
        };
        let group = pick(&a.plot_group, Some(x))?.filter(|&g| g != x);
        // the other parameters held at their first point's value
        let held: Vec<usize> = params
            .iter()
            .copied()
            .filter(|&j| j != x && Some(j) != group)
            .collect();
        let rows: Vec<usize> = (0..t.rows.len())
            .filter(|&i| held.iter().all(|&j| t.rows[i][j] == t.rows[0][j]))
            .collect();
        let sub = |v: &[Option<f64>]| -> Vec<Option<f64>> { rows.iter().map(|&i| v[i]).collect() };
        let xs: Vec<f64> = sub(&numbers(t, x))
            .into_iter()
            .map(|v| v.unwrap_or(f64::NAN))
            .collect();
        let gs: Option<Vec<f64>> = group.map(|g| {
            sub(&numbers(t, g))
                .into_iter()
                .map(|v| v.unwrap_or(f64::NAN))
                .collect()
        });
        let st: Vec<sp::PointStatus> = rows.iter().map(|&i| status[i]).collect();
        let mut metrics = Vec::new();
        for m in &a.plot {
            match col(m).filter(|&j| numeric(j) && j >= sweep::point_columns(spec)) {
                Some(j) => metrics.push((j, sub(&numbers(t, j)))),
                None => eprintln!("warning: --plot: the table has no numeric result column `{m}`; no figure for it"),
            }
        }
        if !metrics.is_empty() && !rows.is_empty() {
            let held_note: Vec<String> = held
                .iter()
                .map(|&j| format!("{} = {}", t.columns[j].name, cell_text(&t.rows[0][j])))
                .collect();
            let title = if held_note.is_empty() {
                title(base).to_string()
            } else {
                format!("{} ({})", title(base), held_note.join(", "))
            };
            let (xn, xu) = (t.columns[x].name.as_str(), t.columns[x].unit.as_str());
            let fam = sp::CurveFamily {
                title: &title,
                x: sp::Param {
                    name: xn,
                    unit: xu,
                    values: &xs,
                },
                group: group.zip(gs.as_deref()).map(|(g, v)| sp::Param {
                    name: &t.columns[g].name,
                    unit: &t.columns[g].unit,
                    values: v,
                }),
                metrics: metrics
                    .iter()
                    .map(|(j, v)| sp::Metric {
                        name: &t.columns[*j].name,
                        unit: &t.columns[*j].unit,
                        values: v,
                    })
                    .collect(),
                status: &st,
            };
            let name = format!("curves-{}.png", slug(xn));
            sp::plot_curve_family(
                &dir.join(&name),
                &fam,
                (1200, 300 + 300 * metrics.len() as u32),
            )?;
            written.push(name);
            if let (Some(g), Some(gv)) = (group, gs.as_deref()) {
                for (j, v) in &metrics {
                    let map = sp::HeatMap {
                        title: &title,
                        x: sp::Param {
                            name: xn,
                            unit: xu,
                            values: &xs,
                        },
                        y: sp::Param {
                            name: &t.columns[g].name,
                            unit: &t.columns[g].unit,
                            values: gv,
                        },
                        metric: sp::Metric {
                            name: &t.columns[*j].name,
                            unit: &t.columns[*j].unit,
                            values: v,
                        },
                        status: &st,
                    };
                    let name = format!("heatmap-{}.png", slug(&t.columns[*j].name));
                    sp::plot_heat_map(&dir.join(&name), &map, (1000, 800))?;
                    written.push(name);
                }
            }
        }
    }
    if let (
        Some(period),
        PointAnalysis::Modes {
            period: Some((_, h)),
            ..
        },
    ) = (a.period_m, &a.analysis)
    {
        if let Some((speeds, lines)) = sweep::campbell::mode_lines(t) {
            let labels: Vec<String> = (1..=lines.len()).map(|k| format!("mode {k}")).collect();
            let harmonics: Vec<u32> = (1..=*h as u32).collect();
            let label = format!("L = {period} m");
            let crossings: Vec<sp::Crossing> = sweep::campbell::crossings(t, period, *h)
                .iter()
                .map(|c| sp::Crossing {
                    speed: c.speed_m_per_s,
                    frequency: c.frequency_hz,
                    suppressed: c.gain.is_some_and(|g| g < SUPPRESSED_BELOW),
                })
                .collect();
            let lo = speeds.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if lo.is_finite() && hi > lo {
                let fig = sp::Campbell {
                    title: title(base),
                    modes: lines
                        .iter()
                        .zip(&labels)
                        .map(|(f, l)| sp::ModeCurve {
                            label: l,
                            speed: &speeds,
                            frequency: f,
                        })
                        .collect(),
                    excitations: vec![sp::Excitation {
                        label: &label,
                        spacing: period,
                        harmonics: &harmonics,
                    }],
                    crossings: &crossings,
                    speed_range: (lo, hi),
                    frequency_max: None,
                    speed_unit: sp::SpeedUnit::MetresPerSecond,
                };
                sp::plot_campbell(&dir.join("campbell.png"), &fig, (1200, 900))?;
                written.push("campbell.png".into());
            }
        }
    }
    Ok(written)
}

/// Crossings whose geometric gain is below this are drawn as suppressed.
const SUPPRESSED_BELOW: f64 = 0.1;

fn cell_text(c: &Cell) -> String {
    match c {
        Cell::Float(x) => trackdyn_io::typography::significant(*x, 4),
        Cell::Int(i) => i.to_string(),
        Cell::Text(s) => s.clone(),
        Cell::Bool(b) => b.to_string(),
        Cell::Missing => String::new(),
    }
}

/// A file-name-safe form of a column name.
fn slug(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Folder of point `i`'s own files, zero-padded to the design's size.
fn point_dir(i: usize, total: usize) -> String {
    let width = total.saturating_sub(1).to_string().len().max(4);
    format!("{i:0width$}")
}

/// `points/NNNN/series.csv` of every finished point: those written by an
/// earlier commit are linked (or copied) from `out`, the new ones written
/// from memory and then dropped from it.
fn keep_series(out: &Path, dir: &Path, total: usize, results: &mut [PointResult]) -> Result<()> {
    let points = dir.join("points");
    super::create_dir(&points)?;
    for r in results.iter_mut() {
        let name = point_dir(r.index, total);
        let here = points.join(&name);
        match r.series.take() {
            Some(s) => {
                super::create_dir(&here)?;
                let columns: Vec<trackdyn_io::Column> = s
                    .channels
                    .iter()
                    .zip(&s.values)
                    .map(|((n, u), v)| trackdyn_io::Column {
                        name: n,
                        unit: u,
                        values: v,
                    })
                    .collect();
                trackdyn_io::series::write_series_csv(&here.join("series.csv"), &s.time, &columns)?;
            }
            None => {
                let old = out.join("points").join(&name).join("series.csv");
                if old.is_file() {
                    super::create_dir(&here)?;
                    let new = here.join("series.csv");
                    if std::fs::hard_link(&old, &new).is_err() {
                        std::fs::copy(&old, &new)
                            .with_context(|| format!("cannot copy {}", old.display()))?;
                    }
                }
            }
        }
    }
    Ok(())
}

/// The finished points of the sweep in `out`, which must be this sweep.
fn resumed(out: &Path, identity: &str, spec: &SweepSpec) -> Result<Vec<PointResult>> {
    let meta_path = out.join("sweep.json");
    let text = std::fs::read_to_string(&meta_path)
        .with_context(|| format!("--resume: cannot read {}", meta_path.display()))?;
    let meta: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("--resume: {} is not JSON", meta_path.display()))?;
    if meta["sweep"]["identity_sha256"].as_str() != Some(identity) {
        bail!(
            "--resume: {} holds a different sweep (scenario, parameters, design or analysis differ); \
             run without --resume to replace it",
            out.display()
        );
    }
    // the columns as the sweep described them (their kinds read the CSV exactly)
    let mut columns = Vec::new();
    for c in meta["columns"]
        .as_array()
        .map(Vec::as_slice)
        .unwrap_or_default()
    {
        let s = |k: &str| c[k].as_str().unwrap_or_default();
        let kind = trackdyn_io::table::ColumnKind::parse(s("kind")).with_context(|| {
            format!(
                "--resume: column `{}` of {} has no valid kind",
                s("name"),
                meta_path.display()
            )
        })?;
        columns.push(trackdyn_io::table::TableColumn::new(
            s("name"),
            s("unit"),
            kind,
            s("description"),
        ));
    }
    let rows = read_table_csv(&out.join("table.csv"), &columns)?;
    let first_metric = sweep::point_columns(spec);
    let mut results = Vec::new();
    for row in rows {
        let index = match row.first() {
            Some(Cell::Int(i)) if *i >= 0 => *i as usize,
            _ => bail!("--resume: table.csv has a row without a point index"),
        };
        let text = |k: usize| match row.get(k) {
            Some(Cell::Text(s)) => s.clone(),
            _ => String::new(),
        };
        let status = PointStatus::from_name(&text(1))
            .with_context(|| format!("--resume: point {index} has no valid status"))?;
        let metrics = if status == PointStatus::Failed {
            Vec::new()
        } else {
            columns
                .iter()
                .zip(&row)
                .skip(first_metric)
                .map(|(c, v)| Metric {
                    name: c.name.clone(),
                    unit: c.unit.clone(),
                    description: c.description.clone(),
                    value: v.clone(),
                })
                .collect()
        };
        results.push(PointResult {
            index,
            status,
            error: text(2),
            warnings: text(3).split_whitespace().map(str::to_string).collect(),
            metrics,
            series: None,
        });
    }
    Ok(results)
}

/// The engine's column kind as trackdyn-io's (one to one).
fn io_kind(k: ColumnKind) -> trackdyn_io::table::ColumnKind {
    use trackdyn_io::table::ColumnKind as Io;
    match k {
        ColumnKind::Float => Io::Float,
        ColumnKind::Int => Io::Int,
        ColumnKind::Text => Io::Text,
        ColumnKind::Bool => Io::Bool,
    }
}

/// The engine's table as trackdyn-io's (kinds and cells one to one).
fn io_table(t: &SweepTable) -> Result<trackdyn_io::table::Table> {
    use trackdyn_io::table as io;
    let columns = t
        .columns
        .iter()
        .map(|c| io::TableColumn::new(&c.name, &c.unit, io_kind(c.kind), &c.description))
        .collect();
    let rows = t
        .rows
        .iter()
        .map(|r| {
            r.iter()
                .map(|c| match c {
                    Cell::Float(x) => io::Cell::Float(*x),
                    Cell::Int(i) => io::Cell::Int(*i),
                    Cell::Text(s) => io::Cell::Text(s.clone()),
                    Cell::Bool(b) => io::Cell::Bool(*b),
                    Cell::Missing => io::Cell::Missing,
                })
                .collect()
        })
        .collect();
    Ok(io::Table::new(columns, rows, Vec::new())?)
}

fn write_table_csv(path: &Path, t: &SweepTable) -> Result<()> {
    trackdyn_io::table::write_tidy_csv(path, &io_table(t)?)?;
    Ok(())
}

/// The rows of a sweep's `table.csv` with `columns`, as engine cells.
fn read_table_csv(
    path: &Path,
    columns: &[trackdyn_io::table::TableColumn],
) -> Result<Vec<Vec<Cell>>> {
    use trackdyn_io::table as io;
    let t = io::read_tidy_csv(path, columns, Vec::new())
        .with_context(|| "--resume: the table of the sweep")?;
    Ok(t.rows()
        .iter()
        .map(|r| {
            r.iter()
                .map(|c| match c {
                    io::Cell::Float(x) => Cell::Float(*x),
                    io::Cell::Int(i) => Cell::Int(*i),
                    io::Cell::Text(s) => Cell::Text(s.clone()),
                    io::Cell::Bool(b) => Cell::Bool(*b),
                    io::Cell::Missing => Cell::Missing,
                })
                .collect()
        })
        .collect())
}
