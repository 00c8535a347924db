//! `kedsweep analyze FILE`: the time-series indicators (Rosenstein λ₁ with its fit region,
//! the 0–1 test, the dominant frequency, the velocity-zero section count, the label) of
//! columns of a Parquet or CSV file — measured data as much as kedsweep's own series.
//! A kedsweep series file or table directory (`OUT/series`) holds many cases: `--case`
//! picks one, and only its rows are read (`input`).

mod input;

use std::path::{Path, PathBuf};

use ndarray::Array1;

use crate::chaos::series::{SeriesIndicators, analyze_series};
use crate::output::schema::series::velocity_of;
use crate::output::schema::{CASE_ID, T_S, cases, table};
use crate::study::error::closest;

/// The indicators of one column.
pub struct ColumnReport {
    pub column: String,
    pub indicators: SeriesIndicators,
}

/// What `analyze` found: per column, and the case the rows belong to (kedsweep series).
pub struct Analysis {
    pub reports: Vec<ColumnReport>,
    pub case_id: Option<String>,
}

/// Reads `file` and analyses `columns` (default: every numeric column but the time and
/// kedsweep's velocity columns) against `time_column` (default: t_s, t, time or time_s).
pub fn analyze(
    file: &Path,
    columns: &[String],
    time_column: Option<&str>,
    case: Option<&str>,
) -> anyhow::Result<Analysis> {
    let ext = file
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let (table, case_id) = match ext.as_str() {
        _ if file.is_dir() => input::read_parquet(file, case)?,
        "parquet" | "pq" => input::read_parquet(file, case)?,
        "csv" => (input::read_csv(file)?, None),
        _ => {
            return Err(anyhow::anyhow!(
                "{}: unknown format; valid: a .parquet or .csv file, or a table directory (OUT/series)",
                file.display()
            ));
        }
    };
    let names: Vec<&str> = table.names.iter().map(String::as_str).collect();
    let find = |name: &str| -> anyhow::Result<usize> {
        names.iter().position(|n| *n == name).ok_or_else(|| {
            let hint = closest(name, names.iter().copied())
                .map(|c| format!("; did you mean `{c}`?"))
                .unwrap_or_default();
            anyhow::anyhow!(
                "{}: no numeric column `{name}` (columns: {}){hint}",
                file.display(),
                names.join(", ")
            )
        })
    };
    let time = match time_column {
        Some(t) => find(t)?,
        None => [T_S, "t", "time", "time_s"]
            .iter()
            .find_map(|t| names.iter().position(|n| n == t))
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: no time column (t_s, t, time or time_s); name it with --time-column",
                    file.display()
                )
            })?,
    };
    let chosen: Vec<usize> = if columns.is_empty() {
        let velocities: Vec<&str> = names.iter().filter_map(|n| velocity_of(n)).collect();
        // Columns that are null throughout (the Duffing model's y…wz) are not data.
        (0..names.len())
            .filter(|&k| {
                k != time
                    && !velocities.contains(&names[k])
                    && table.values[k].iter().any(|v| !v.is_nan())
            })
            .collect()
    } else {
        columns.iter().map(|c| find(c)).collect::<Result<_, _>>()?
    };
    // Sorted by time.
    let mut order: Vec<usize> = (0..table.values[time].len()).collect();
    order.sort_by(|&a, &b| table.values[time][a].total_cmp(&table.values[time][b]));
    let sorted = |k: usize| Array1::from_iter(order.iter().map(|&i| table.values[k][i]));
    let t = sorted(time);
    let reports = chosen
        .into_iter()
        .map(|k| {
            let x = sorted(k);
            let v = velocity_of(names[k])
                .and_then(|v| names.iter().position(|n| *n == v))
                .map(sorted);
            let indicators = analyze_series(t.view(), x.view(), v.as_ref().map(|v| v.view()), 0)
                .map_err(|e| anyhow::anyhow!("{}: column `{}`: {e}", file.display(), names[k]))?;
            Ok(ColumnReport {
                column: names[k].to_string(),
                indicators,
            })
        })
        .collect::<anyhow::Result<_>>()?;
    Ok(Analysis { reports, case_id })
}

/// The tangent-method λ₁ of `case_id` from the cases table of the run that `series`
/// belongs to (`OUT/series/part.parquet` or `OUT/series` → `OUT/cases/`): λ₁ ± its 95 %
/// interval, the status and window, the twin's difference; none outside a kedsweep run.
pub fn tangent_summary(series: &Path, case_id: &str) -> Option<String> {
    let table_dir = if series.is_dir() {
        series
    } else {
        series.parent()?
    };
    let cases_dir = table_dir.parent()?.join(table::CASES);
    let wanted = std::sync::Arc::new(std::collections::BTreeSet::from([case_id.to_string()]));
    let cases = crate::output::read::read_table_where(&cases_dir, None, Some(&wanted)).ok()?;
    let row = *cases.rows_where(CASE_ID, case_id).first()?;
    let number = |name: &str| {
        cases
            .numbers(name)
            .map(|v| v[row])
            .filter(|v| v.is_finite())
    };
    let text = |name: &str| {
        cases
            .texts(name)
            .map(|v| v[row].clone())
            .unwrap_or_default()
    };
    let status = text(cases::LLE_STATUS);
    let Some(lle) = number(cases::LLE_PER_S) else {
        return Some(format!("tangent λ₁ ({case_id}): none ({status})"));
    };
    let mut out = format!("tangent λ₁ ({case_id}) = {lle:.4}");
    if let Some(ci) = number(cases::LLE_CI95_PER_S) {
        let batches =
            number(cases::LLE_BATCHES).map_or(String::new(), |b| format!(", {b:.0} batches"));
        let se = number(cases::LLE_STDERR_PER_S).unwrap_or(f64::NAN);
        out += &format!(" ± {ci:.4} 1/s (95 %; standard error {se:.4}{batches})");
    } else {
        out += " 1/s (no error bar: fewer than 20 renormalisations)";
    }
    if let (Some(w), Some(t)) = (number(cases::LLE_WINDOW_S), number(cases::LLE_TRANSIENT_S)) {
        out += &format!(" over {w:.3} s after a {t:.3} s transient");
    }
    out += &format!(": {status}");
    if let Some(d) = number(cases::LLE_TWIN_MINUS_TANGENT_PER_S) {
        out += &format!("; twin − tangent {d:+.4} 1/s");
    }
    Some(out)
}

/// One JSON object per column: `{ "column", "lle_per_s", "lle_fit_start_s",
/// "lle_fit_end_s", "k01", "dominant_freq_hz", "label", "samples", "section_points",
/// "line_fraction", "fundamental_hz", "notes" }`.
pub fn to_json(r: &ColumnReport) -> serde_json::Value {
    let i = &r.indicators;
    serde_json::json!({
        "column": r.column,
        "lle_per_s": i.lle.as_ref().map(|l| l.lle_per_s),
        "lle_fit_start_s": i.lle.as_ref().map(|l| l.fit_start_s),
        "lle_fit_end_s": i.lle.as_ref().map(|l| l.fit_end_s),
        "k01": i.k01,
        "dominant_freq_hz": i.dominant_freq_hz,
        "label": i.label.map(|l| l.name()),
        "samples": i.samples,
        "section_points": i.section_points,
        "line_fraction": i.lines.as_ref().map(|l| l.fraction),
        "fundamental_hz": i.lines.as_ref().and_then(|l| l.fundamental_hz()),
        "notes": i.notes,
    })
}

pub fn to_text(reports: &[ColumnReport]) -> String {
    let opt = |x: Option<f64>, d: usize| x.map_or("—".to_string(), |v| format!("{v:.d$}"));
    let mut out = String::from(
        "column      samples  dominant_hz  sections     k01   lle_per_s  fit_s          label\n",
    );
    for r in reports {
        let i = &r.indicators;
        let fit = i.lle.as_ref().map_or("—".to_string(), |l| {
            format!("{:.2}–{:.2}", l.fit_start_s, l.fit_end_s)
        });
        out.push_str(&format!(
            "{:<10}  {:>7}  {:>11}  {:>8}  {:>6}  {:>10}  {:<13}  {}\n",
            r.column,
            i.samples,
            opt(i.dominant_freq_hz, 4),
            i.section_points,
            opt(i.k01, 3),
            opt(i.lle.as_ref().map(|l| l.lle_per_s), 4),
            fit,
            i.label.map_or("—", |l| l.name())
        ));
    }
    out.push_str("the first 10 % of the samples is skipped as transient; — : not decidable from this series\n");
    for r in reports {
        for note in &r.indicators.notes {
            out.push_str(&format!("{}: {note}\n", r.column));
        }
    }
    out
}

/// `kedsweep analyze FILE`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A .parquet or .csv file with a time column, or a table directory (OUT/series).
    file: PathBuf,
    /// Columns to analyse (default: every numeric column but time and velocities).
    #[arg(long = "column", value_name = "NAME")]
    columns: Vec<String>,
    /// The time column (default: t_s, t, time or time_s).
    #[arg(long, value_name = "NAME")]
    time_column: Option<String>,
    /// The case to analyse when the file holds several (a case_id column): its case id,
    /// its label, or its index (for a run's `OUT/series`, whose `OUT/cases` is beside it).
    #[arg(long, value_name = "CASE_ID|LABEL|INDEX")]
    case: Option<String>,
    /// One JSON object per column, one per line (JSON Lines).
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> super::Outcome {
    let file = &args.file;
    let analysis = analyze(
        file,
        &args.columns,
        args.time_column.as_deref(),
        args.case.as_deref(),
    )?;
    let tangent = analysis
        .case_id
        .as_deref()
        .and_then(|id| tangent_summary(file, id));
    if args.json {
        for r in &analysis.reports {
            println!("{}", to_json(r));
        }
    } else {
        print!("{}", to_text(&analysis.reports));
        if let Some(line) = tangent {
            println!("{line}");
        }
    }
    Ok(super::ExitCode::Success)
}
