//! `kedsweep plan`: the expanded cases of a study, as a table or one JSON object.

use std::fmt::Write as _;

use rayon::prelude::*;

use crate::chaos::convergence;
use crate::study::Study;

/// `{ "study", "model", "count", "varied", "cases": [{ "index", "case_id", "label",
/// "parameters": { path: value } }], "warnings": [{ "index", "message", … }] }`.
pub fn to_json(
    study: &Study,
    warnings: &[ShortWindow],
    plausibility: &[crate::study::plausible::Warning],
) -> serde_json::Value {
    let c = crate::sweep::cost::estimate(study);
    let cost = serde_json::json!({
        "cases": c.cases,
        "steps": c.steps as f64,
        "simulated_s": c.simulated_s,
        "core_hours": c.core_hours,
        "output_bytes": c.output_bytes,
    });
    let cases: Vec<serde_json::Value> = study
        .cases
        .iter()
        .map(|case| {
            let parameters: serde_json::Map<String, serde_json::Value> = case
                .parameters()
                .into_iter()
                .map(|(path, value)| (path, value.to_json()))
                .collect();
            serde_json::json!({
                "index": case.index,
                "case_id": case.case_id,
                "label": case.label,
                "parameters": parameters,
            })
        })
        .collect();
    serde_json::json!({
        "study": study.name,
        "model": study.model.name(),
        "count": study.cases.len(),
        "varied": study.varied.iter().map(|&i| study.registry.param(i).path).collect::<Vec<_>>(),
        "cases": cases,
        "warnings": warnings.iter().map(|w| serde_json::json!({
            "index": w.index,
            "kind": "lle_window_short",
            "decay_rate_per_s": w.decay_rate_per_s,
            "transient_s": w.transient_s,
            "window_s": w.window_s,
            "needed_window_s": w.needed_s,
            "suggested_duration_s": w.duration_s,
            "message": w.message(),
        })).chain(plausibility.iter().map(|w| serde_json::json!({
            "index": w.index,
            "kind": "plausibility",
            "key": w.key,
            "cases": w.cases,
            "message": w.text(),
        }))).collect::<Vec<_>>(),
        "cost": cost,
    })
}

/// A table: index, case id, label and every varied parameter.
pub fn to_text(study: &Study) -> String {
    let mut header = vec!["index".to_string(), "case_id".into(), "label".into()];
    header.extend(
        study
            .varied
            .iter()
            .map(|&i| study.registry.param(i).path.to_string()),
    );
    let mut rows = vec![header];
    for case in &study.cases {
        let mut row = vec![
            case.index.to_string(),
            case.case_id.clone(),
            case.label.clone(),
        ];
        row.extend(
            study
                .varied
                .iter()
                .map(|&i| match study.registry.param(i).get(&case.params) {
                    crate::study::value::Value::Text(s) => s,
                    v => v.to_string(),
                }),
        );
        rows.push(row);
    }
    let widths: Vec<usize> = (0..rows[0].len())
        .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut out = format!(
        "study \"{}\" (model {}): {} case{}\n",
        study.name,
        study.model.name(),
        study.cases.len(),
        if study.cases.len() == 1 { "" } else { "s" }
    );
    for row in &rows {
        let cells: Vec<String> = row
            .iter()
            .zip(&widths)
            .map(|(cell, w)| format!("{cell:<w$}"))
            .collect();
        let _ = writeln!(out, "{}", cells.join("  ").trim_end());
    }
    out
}

/// One case whose λ₁ window cannot satisfy the convergence rule (MODEL.md §9) for a rate
/// of the size its damping implies, ζ₁ω₁ (a damped regular motion has λ₁ ≈ −ζ₁ω₁).
#[derive(Debug, Clone, PartialEq)]
pub struct ShortWindow {
    pub index: usize,
    pub label: String,
    pub decay_rate_per_s: f64,
    pub transient_s: f64,
    pub window_s: f64,
    /// max(10/(ζ₁ω₁), 100 renormalisations), s.
    pub needed_s: f64,
    /// The shortest duration whose window (after its own transient) is long enough, s.
    pub duration_s: f64,
}

impl ShortWindow {
    pub fn message(&self) -> String {
        format!(
            "case {} ({}): the λ₁ window is {:.3} s (duration − transient {:.3} s), shorter than the {:.3} s = max(10/(ζ₁ω₁), 100 renormalisations) a rate of ζ₁ω₁ = {:.3} 1/s needs: λ₁ will be window_short (a finite-time rate); a duration of ≥ {:.3} s would do",
            self.index,
            self.label,
            self.window_s,
            self.transient_s,
            self.needed_s,
            self.decay_rate_per_s,
            self.duration_s
        )
    }
}

/// The cases of `study` whose window is too short, when the tangent λ₁ is on.
pub fn short_windows(study: &Study) -> Vec<ShortWindow> {
    let l = &study.indicators.lyapunov;
    if !l.enabled {
        return Vec::new();
    }
    study
        .cases
        .par_iter()
        .filter_map(|case| {
            let rate = crate::case::integrate::slowest_decay_rate(case)?;
            let transient_s = crate::case::integrate::transient_of(case, l.transient, Some(rate));
            let sim = &case.params.simulation;
            let window_s = sim.duration - transient_s;
            let needed_s = convergence::minimum_window(rate, l.renorm_steps as f64 * sim.dt);
            // d − transient(d) ≥ needed, transient(d) = min(2/(ζ₁ω₁), d/2) by default.
            let duration_s = match l.transient {
                Some(t) => needed_s + t,
                None => (needed_s + convergence::default_transient(rate, f64::INFINITY))
                    .min(2.0 * needed_s),
            };
            (window_s < needed_s).then(|| ShortWindow {
                index: case.index,
                label: case.label.clone(),
                decay_rate_per_s: rate,
                transient_s,
                window_s,
                needed_s,
                duration_s,
            })
        })
        .collect()
}

/// `kedsweep plan STUDY`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    file: super::StudyFile,
    /// Print one JSON object on stdout instead of a table.
    #[arg(long)]
    json: bool,
}

/// Prints the cases, then at most a few warnings about short λ₁ windows on stderr.
pub fn run(args: Args) -> super::Outcome {
    let study = args.file.load()?;
    let warnings = short_windows(&study);
    let plausibility = study.plausibility_warnings();
    if args.json {
        println!("{}", to_json(&study, &warnings, &plausibility));
    } else {
        print!("{}", to_text(&study));
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let wall_s = crate::sweep::cost::wall_s(&study, cores);
        println!(
            "cost: {}",
            crate::sweep::cost::estimate(&study).text(cores, wall_s)
        );
    }
    for w in &plausibility {
        eprintln!("warning: {}", w.text());
    }
    const SHOWN: usize = 5;
    for w in warnings.iter().take(SHOWN) {
        eprintln!("warning: {}", w.message());
    }
    if warnings.len() > SHOWN {
        eprintln!(
            "warning: … and {} more cases whose λ₁ window is too short to converge",
            warnings.len() - SHOWN
        );
    }
    Ok(super::ExitCode::Success)
}
