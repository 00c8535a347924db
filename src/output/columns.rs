//! Column names of the Parquet tables: every registry parameter as a column named after
//! its path (section prefix `mechanism.`/`simulation.` dropped, dots as `_`) with its
//! unit as a suffix (`diameter_m`, `dt_s`, `platform_mass_kg`), and its Arrow type.

use arrow_schema::{DataType, Field};
use std::sync::Arc;

use crate::study::registry::{Check, Param};

fn unit_suffix(unit: &str) -> &'static str {
    match unit {
        "m" => "_m",
        "s" => "_s",
        "kg" => "_kg",
        "Hz" => "_hz",
        "1/s" => "_per_s",
        "rad" => "_rad",
        "rad/s" => "_rad_s",
        "N" => "_n",
        "N/m" => "_n_per_m",
        "N/m³" => "_n_per_m3",
        "N·s/m" => "_n_s_per_m",
        "m/s" => "_m_s",
        "m/s²" => "_m_s2",
        "kg·m²" => "_kg_m2",
        "Pa" => "_pa",
        "kg/m³" => "_kg_m3",
        _ => "",
    }
}

/// A declared unit as a column suffix: the known ones as for built-in parameters, any
/// other lower-cased with every run of other characters as `_` (`"mm"` → `_mm`).
fn declared_suffix(unit: &str) -> String {
    let known = unit_suffix(unit);
    if !known.is_empty() || unit.is_empty() {
        return known.to_string();
    }
    let mut slug = String::new();
    for c in unit.chars() {
        if c.is_ascii_alphanumeric() {
            slug.push(c.to_ascii_lowercase());
        } else if !slug.ends_with('_') {
            slug.push('_');
        }
    }
    format!("_{}", slug.trim_matches('_'))
}

/// The column name of a parameter.
pub fn column_name(param: &Param) -> String {
    if let Some(declared) = param.path.strip_prefix("trajectories.") {
        // `trajectories.orbit.frequency` in Hz → `trajectory_orbit_frequency_hz`.
        return format!(
            "trajectory_{}{}",
            declared.replace('.', "_"),
            declared_suffix(param.unit)
        );
    }
    let path = param
        .path
        .strip_prefix("mechanism.")
        .or_else(|| param.path.strip_prefix("simulation."))
        .unwrap_or(param.path);
    let base = path.replace('.', "_");
    let suffix = unit_suffix(param.unit);
    if base.ends_with(suffix) {
        base
    } else {
        format!("{base}{suffix}")
    }
}

/// A dictionary-encoded string column type (labels, names, statuses).
pub fn dictionary() -> DataType {
    DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8))
}

/// A list-of-reals column type (vector parameters, spectra, spectral peaks).
pub fn reals_list() -> DataType {
    DataType::List(Arc::new(Field::new("item", DataType::Float64, true)))
}

/// The Arrow type of a parameter's column.
pub fn column_type(param: &Param) -> DataType {
    match param.check {
        Check::Integer { .. } => DataType::Int32,
        Check::Name | Check::OneOf(_) => dictionary(),
        Check::Bool => DataType::Boolean,
        Check::Reals(_) => reals_list(),
        _ => DataType::Float64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::registry::{PARAMS, find};

    #[test]
    fn parameter_columns_are_named_with_their_units_and_unique() {
        let name = |p: &str| column_name(find(p).unwrap().1);
        assert_eq!(name("diameter"), "diameter_m");
        assert_eq!(name("platform_mass"), "platform_mass_kg");
        assert_eq!(name("simulation.dt"), "dt_s");
        assert_eq!(name("simulation.time_unit"), "time_unit_s");
        assert_eq!(name("damping.frequency_a_hz"), "damping_frequency_a_hz");
        assert_eq!(
            name("duffing.forcing_frequency"),
            "duffing_forcing_frequency_rad_s"
        );
        let mut all: Vec<String> = PARAMS.iter().map(column_name).collect();
        all.sort();
        all.dedup();
        assert_eq!(all.len(), PARAMS.len());
    }
}
