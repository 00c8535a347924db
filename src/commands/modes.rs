//! `kedsweep modes`: natural frequencies and energy splits of one case at one time, as a
//! table or one JSON object.

use std::fmt::Write as _;

use crate::fem::modal::{self, Mode};
use crate::fem::statics;
use crate::study::{ResolvedCase, Study};

/// What `modes` computed for one case.
pub struct ModesReport {
    pub case_id: String,
    pub label: String,
    pub time_s: f64,
    pub n_dof: usize,
    pub preloaded: bool,
    pub modes: Vec<Mode>,
}

/// Picks a case by index, case id or label.
pub fn select<'a>(study: &'a Study, which: Option<&str>) -> anyhow::Result<&'a ResolvedCase> {
    let Some(which) = which else {
        return study
            .cases
            .first()
            .ok_or_else(|| anyhow::anyhow!("the study has no cases"));
    };
    let position = crate::study::one_case::find(study, which)?;
    Ok(&study.cases[position])
}

/// Modes of `case` at time `t`, with K_L or, `preloaded`, K_T at the static deflection.
pub fn compute(
    case: &ResolvedCase,
    t: f64,
    count: usize,
    preloaded: bool,
) -> anyhow::Result<ModesReport> {
    let model = crate::case::integrate::model_of(case).ok_or_else(|| {
        anyhow::anyhow!(
            "case {} is not a 4-ups-upu case: modes are computed for the mechanism",
            case.label
        )
    })?;
    let (lo, hi) = model.geometry.stroke();
    let pose = model.pose(t);
    if let Some((i, l)) = pose
        .limbs
        .iter()
        .enumerate()
        .find(|(_, l)| !(l.length >= lo && l.length <= hi))
    {
        return Err(anyhow::anyhow!(
            "--time {t}: limb {} is {:.6} m long, outside the stroke {lo} m ≤ l ≤ {hi} m",
            i + 1,
            l.length
        ));
    }
    let frozen = model.freeze(&pose);
    let stiffness = if preloaded {
        let q = statics::static_deflection(&model, &frozen, &pose)
            .map_err(|e| anyhow::anyhow!("static preload: {e}"))?;
        let loads = model.joint_loads(&frozen, &pose);
        Some(statics::dense_tangent(&model, &frozen, &q, &loads))
    } else {
        None
    };
    let modes = modal::modes(&model, &frozen, stiffness.as_ref(), count)?;
    Ok(ModesReport {
        case_id: case.case_id.clone(),
        label: case.label.clone(),
        time_s: t,
        n_dof: model.n_dof(),
        preloaded,
        modes,
    })
}

/// `{ "case_id", "label", "time_s", "n_dof", "preloaded", "modes": [{ "index",
/// "frequency_hz", "axial", "bending", "torsion", "platform" }] }`.
pub fn to_json(report: &ModesReport) -> serde_json::Value {
    let modes: Vec<serde_json::Value> = report
        .modes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            serde_json::json!({
                "index": i + 1,
                "frequency_hz": m.frequency_hz,
                "axial": m.axial,
                "bending": m.bending,
                "torsion": m.torsion,
                "platform": m.platform,
            })
        })
        .collect();
    serde_json::json!({
        "case_id": report.case_id,
        "label": report.label,
        "time_s": report.time_s,
        "n_dof": report.n_dof,
        "preloaded": report.preloaded,
        "modes": modes,
    })
}

pub fn to_text(report: &ModesReport) -> String {
    let mut out = format!(
        "case {} ({}) at t = {} s{}: {} DOF\n",
        report.label,
        report.case_id,
        report.time_s,
        if report.preloaded { ", preloaded" } else { "" },
        report.n_dof
    );
    out.push_str("mode  frequency_hz   axial  bending  torsion  platform\n");
    for (i, m) in report.modes.iter().enumerate() {
        let _ = writeln!(
            out,
            "{:>4}  {:>12.4}  {:>6.3}  {:>7.3}  {:>7.3}  {:>8.3}",
            i + 1,
            m.frequency_hz,
            m.axial,
            m.bending,
            m.torsion,
            m.platform
        );
    }
    out.push_str("axial/bending/torsion: fractions of the mode's strain energy; platform: fraction of its kinetic energy\n");
    out
}

/// `kedsweep modes STUDY`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    file: super::StudyFile,
    /// The case: its index in the study, its case id or its label (default: the first
    /// case).
    #[arg(long, value_name = "INDEX|CASE_ID|LABEL")]
    case: Option<String>,
    /// The time of the pose, s.
    #[arg(long, value_name = "T", default_value_t = 0.0)]
    time: f64,
    /// How many of the lowest modes to print.
    #[arg(long, value_name = "N", default_value_t = 12)]
    count: usize,
    /// Use the tangent stiffness at the static deflection under the load at T
    /// (geometric stiffness of the preload) instead of K_L.
    #[arg(long)]
    preloaded: bool,
    /// Print one JSON object on stdout instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> super::Outcome {
    let study = args.file.load()?;
    let time = args.time;
    if !(time.is_finite() && time >= 0.0) {
        anyhow::bail!("--time {time}: the time must be ≥ 0 s");
    }
    let report = select(&study, args.case.as_deref())
        .and_then(|case| compute(case, time, args.count, args.preloaded))?;
    if args.json {
        println!("{}", to_json(&report));
    } else {
        print!("{}", to_text(&report));
    }
    Ok(super::ExitCode::Success)
}
