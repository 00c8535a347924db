//! `OUT/study.toml`: the study with every default written out — the base parameters of
//! every section, every material and trajectory, the indicator and output settings — and
//! its `[[grid]]`, `[[case]]` and `[sample]` tables as written, so it expands to the same
//! cases with the same ids. A header says which file it was resolved from.

use toml::{Table, Value as Toml};

use crate::study::Study;
use crate::study::registry::applicable;
use crate::study::settings::SectionSpec;

fn section<'a>(root: &'a mut Table, name: &str) -> &'a mut Table {
    root.entry(name.to_string())
        .or_insert_with(|| Toml::Table(Table::new()))
        .as_table_mut()
        .expect("a section table")
}

/// A `[[grid]]`/`[[case]]` list or `[sample]` with every dotted key (`damping.ratio`,
/// `trajectories.orbit.frequency`) written as one quoted key, so the axes keep the order
/// they were written in (TOML puts sub-tables after plain keys, which would reorder the
/// axes and so the cases).
fn in_written_order(v: &Toml) -> Toml {
    let flat = |t: &Table| -> Table {
        crate::study::axis::flatten(t, &Default::default())
            .into_iter()
            .map(|(name, value, _)| (name, value))
            .collect()
    };
    match v {
        Toml::Array(items) => Toml::Array(
            items
                .iter()
                .map(|i| {
                    i.as_table()
                        .map_or_else(|| i.clone(), |t| Toml::Table(flat(t)))
                })
                .collect(),
        ),
        Toml::Table(t) => {
            let mut out = t.clone();
            if let Some(Toml::Table(ranges)) = t.get("ranges") {
                out.insert("ranges".into(), Toml::Table(flat(ranges)));
            }
            Toml::Table(out)
        }
        other => other.clone(),
    }
}

pub fn to_toml(study: &Study) -> String {
    let mut root = Table::new();
    root.insert("name".into(), Toml::String(study.name.clone()));
    root.insert(
        "description".into(),
        Toml::String(study.description.clone()),
    );
    root.insert("model".into(), Toml::String(study.model.name().into()));
    if !study.accept.is_empty() {
        let keys = study.accept.iter().map(|k| Toml::String(k.clone()));
        root.insert("accept".into(), Toml::Array(keys.collect()));
    }
    let base = &study.base;
    for param in applicable(base) {
        // Derived defaults stay derived: written, they would stop following their source.
        if param.is_derived(base) {
            continue;
        }
        let (sec, key) = param.toml_path.split_once('.').expect("section.key");
        section(&mut root, sec).insert(key.into(), param.get(base).to_toml(param.toml_path));
    }
    if !base.mechanism.trajectory_parameters.is_empty() {
        // Declared parameters set in [mechanism]: trajectories.NAME.PARAMETER = x.
        let mut by_trajectory = Table::new();
        for (key, x) in &base.mechanism.trajectory_parameters {
            let (name, parameter) = key.split_once('.').expect("trajectory.parameter");
            by_trajectory
                .entry(name.to_string())
                .or_insert_with(|| Toml::Table(Table::new()))
                .as_table_mut()
                .expect("a table")
                .insert(parameter.into(), Toml::Float(*x));
        }
        section(&mut root, "mechanism").insert("trajectories".into(), Toml::Table(by_trajectory));
    }
    if study.model == crate::study::ModelKind::Mechanism {
        let materials = section(&mut root, "materials");
        for (name, m) in &study.materials {
            let mut t = Table::new();
            t.insert("youngs_modulus".into(), Toml::Float(m.youngs_modulus));
            t.insert("shear_modulus".into(), Toml::Float(m.shear_modulus));
            t.insert("density".into(), Toml::Float(m.density));
            t.insert("yield_strength".into(), Toml::Float(m.yield_strength));
            materials.insert(name.clone(), Toml::Table(t));
        }
        let trajectories = section(&mut root, "trajectories");
        for (name, t) in &study.trajectories {
            let mut table = Table::new();
            for (key, e) in ["x", "y", "z", "alpha", "beta"].iter().zip(t.components()) {
                table.insert(key.to_string(), Toml::String(e.text().to_string()));
            }
            if !t.declared().is_empty() {
                let mut defaults = Table::new();
                let mut units = Table::new();
                for d in t.declared() {
                    defaults.insert(d.name.clone(), Toml::Float(d.default));
                    if !d.unit.is_empty() {
                        units.insert(d.name.clone(), Toml::String(d.unit.clone()));
                    }
                }
                table.insert("parameters".into(), Toml::Table(defaults));
                if !units.is_empty() {
                    table.insert("units".into(), Toml::Table(units));
                }
            }
            trajectories.insert(name.clone(), Toml::Table(table));
        }
    }
    let ind = &study.indicators;
    let l = &ind.lyapunov;
    let indicators = section(&mut root, "indicators");
    let mut lyapunov = Table::new();
    lyapunov.insert("enabled".into(), Toml::Boolean(l.enabled));
    lyapunov.insert("vectors".into(), Toml::Integer(l.vectors as i64));
    lyapunov.insert("renorm_steps".into(), Toml::Integer(l.renorm_steps as i64));
    if let Some(transient) = l.transient {
        lyapunov.insert("transient".into(), Toml::Float(transient));
    }
    lyapunov.insert("twin".into(), Toml::Boolean(l.twin));
    lyapunov.insert("d0".into(), Toml::Float(l.d0));
    lyapunov.insert("series".into(), Toml::Boolean(l.series));
    indicators.insert("lyapunov".into(), Toml::Table(lyapunov));
    let sections = ind.sections.iter().map(|s| {
        let mut t = Table::new();
        if let Some(after) = s.after {
            t.insert("after".into(), Toml::Float(after));
        }
        match &s.spec {
            SectionSpec::VelocityZero { coordinate } => {
                t.insert("kind".into(), Toml::String("velocity-zero".into()));
                t.insert("coordinate".into(), Toml::String(coordinate.clone()));
            }
            SectionSpec::Hyperplane {
                coordinate,
                level,
                direction,
            } => {
                t.insert("kind".into(), Toml::String("hyperplane".into()));
                t.insert("coordinate".into(), Toml::String(coordinate.clone()));
                t.insert("level".into(), Toml::Float(*level));
                t.insert("direction".into(), Toml::String(direction.word().into()));
            }
            SectionSpec::Stroboscopic { period } => {
                t.insert("kind".into(), Toml::String("stroboscopic".into()));
                if let Some(p) = period {
                    t.insert("period".into(), Toml::Float(*p));
                }
            }
        }
        Toml::Table(t)
    });
    indicators.insert("sections".into(), Toml::Array(sections.collect()));
    let mut zero_one = Table::new();
    zero_one.insert("c_count".into(), Toml::Integer(ind.zero_one_c_count as i64));
    indicators.insert("zero_one".into(), Toml::Table(zero_one));
    let output = section(&mut root, "output");
    output.insert("every".into(), Toml::Integer(study.output.every as i64));
    output.insert("series".into(), Toml::Boolean(study.output.series));
    if let Ok(source) = study.source_text.parse::<Table>() {
        for key in ["grid", "case", "sample"] {
            if let Some(v) = source.get(key) {
                root.insert(key.into(), in_written_order(v));
            }
        }
    }
    let body = toml::to_string_pretty(&root).unwrap_or_default();
    format!(
        "# Resolved by kedsweep {} from {}: every default written out; the grid, cases and\n# sample as in the original. `kedsweep status` and `--resume` read this file.\n{body}",
        env!("CARGO_PKG_VERSION"),
        study.path.display()
    )
}
