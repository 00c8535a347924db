//! Every column name of the five tables and the series layout, defined once: the writers
//! (`output::tables`) build their schemas from these names, and every reader (figures,
//! check, reproduction, analyze) names columns through them. The registry parameters'
//! columns are named by `output::columns` from their paths and units.

/// The case id column of every table.
pub const CASE_ID: &str = "case_id";
/// Time, s: the series, sections and lyapunov tables.
pub const T_S: &str = "t_s";
/// The platform axes of the per-axis columns (`max_abs_x_m`, `label_x`, …).
pub const AXES: [&str; 3] = ["x", "y", "z"];

/// The tables' names: their directories under the output directory.
pub mod table {
    pub const CASES: &str = "cases";
    pub const SERIES: &str = "series";
    pub const LIMBS: &str = "limbs";
    pub const SECTIONS: &str = "sections";
    pub const LYAPUNOV: &str = "lyapunov";
    /// Every table, in the order a batch writes them (cases last: the batch's commit).
    pub const ALL: [&str; 5] = [SERIES, LIMBS, SECTIONS, LYAPUNOV, CASES];
}

/// The column of a registry parameter in the cases table (`diameter` → `diameter_m`).
/// Panics on a path the registry does not have: a misspelt path in the code, not input.
pub fn parameter(path: &str) -> String {
    use crate::study::registry::{PARAMS, index_of};
    super::columns::column_name(&PARAMS[index_of(path)])
}

/// `cases`: one row per case.
pub mod cases {
    pub const INDEX: &str = "index";
    pub const LABEL: &str = "label";
    pub const MODEL: &str = "model";
    /// The limb material's constants, after the parameters.
    pub const MATERIAL: [&str; 4] = [
        "youngs_modulus_pa",
        "shear_modulus_pa",
        "density_kg_m3",
        "yield_strength_pa",
    ];
    pub const YIELD_STRENGTH_PA: &str = MATERIAL[3];
    pub const STATUS: &str = "status";
    pub const MESSAGE: &str = "message";
    pub const WALL_TIME_S: &str = "wall_time_s";
    pub const END_TIME_S: &str = "end_time_s";
    /// The integration statistics (Int64), in `IntegrationStats` order. The columns keep
    /// their first spelling, `factorizations` (a contract); the code spells `factorisation`.
    pub const STATISTICS: [&str; 8] = [
        "steps",
        "time_units",
        "factorizations",
        "factorizations_newton",
        "ldlt_fallbacks",
        "lu_fallbacks",
        "newton_solves",
        "full_newton_steps",
    ];
    pub const MEAN_SOLVES_PER_STEP: &str = "mean_solves_per_step";
    pub const MAX_SOLVES_PER_STEP: &str = "max_solves_per_step";
    pub const N_DOF: &str = "n_dof";
    pub const A_M_PER_S: &str = "a_m_per_s";
    pub const A_K_S: &str = "a_k_s";
    pub const MAX_JOINT_DISPLACEMENT_RATIO: &str = "max_joint_displacement_ratio";
    pub const MAX_ROTATION_RAD: &str = "max_rotation_rad";
    pub const MIN_YIELD_MARGIN: &str = "min_yield_margin";
    pub const YIELDED: &str = "yielded";
    pub const FIRST_YIELD_TIME_S: &str = "first_yield_time_s";
    pub const FIRST_YIELD_LIMB: &str = "first_yield_limb";
    pub const VALID: &str = "valid";
    pub const INVALID_REASON: &str = "invalid_reason";
    pub const LLE_PER_S: &str = "lle_per_s";
    pub const LLE_CONVERGED: &str = "lle_converged";
    pub const LLE_WINDOW_S: &str = "lle_window_s";
    pub const LLE_TWIN_PER_S: &str = "lle_twin_per_s";
    pub const LLE_SERIES_PER_S: &str = "lle_series_per_s";
    pub const LLE_STATUS: &str = "lle_status";
    pub const LLE_STDERR_PER_S: &str = "lle_stderr_per_s";
    pub const LLE_CI95_PER_S: &str = "lle_ci95_per_s";
    pub const LLE_BATCHES: &str = "lle_batches";
    pub const LLE_TRANSIENT_S: &str = "lle_transient_s";
    pub const LLE_TWIN_MINUS_TANGENT_PER_S: &str = "lle_twin_minus_tangent_per_s";
    pub const INDICATOR_NOTES: &str = "indicator_notes";
    /// λ₁…λ_k (a list of k; `lyapunov.vectors = k`), 1/s.
    pub const LYAPUNOV_SPECTRUM_PER_S: &str = "lyapunov_spectrum_per_s";
    /// Their sum, 1/s (with k = 2n: the phase-space contraction rate).
    pub const LYAPUNOV_SUM_PER_S: &str = "lyapunov_sum_per_s";
    /// The Kaplan–Yorke dimension of the k exponents (null when the k do not place it).
    pub const KAPLAN_YORKE_DIMENSION: &str = "kaplan_yorke_dimension";

    /// `f1_hz` … `f6_hz`: natural frequency `k` (from 1) at t = 0.
    pub fn frequency(k: usize) -> String {
        format!("f{k}_hz")
    }
    /// `max_abs_x_m`: the largest |displacement| of the platform along `axis`.
    pub fn max_abs(axis: &str) -> String {
        format!("max_abs_{axis}_m")
    }
    /// `rms_x_m`.
    pub fn rms(axis: &str) -> String {
        format!("rms_{axis}_m")
    }
    /// `k01_x`: the 0–1 test's K.
    pub fn k01(axis: &str) -> String {
        format!("k01_{axis}")
    }
    /// `dominant_freq_x_hz`.
    pub fn dominant_freq(axis: &str) -> String {
        format!("dominant_freq_{axis}_hz")
    }
    /// `label_x`: the motion's label.
    pub fn label(axis: &str) -> String {
        format!("label_{axis}")
    }
    /// `sections_x`: the number of velocity-zero crossings.
    pub fn sections(axis: &str) -> String {
        format!("sections_{axis}")
    }
    /// `peak_freqs_x_hz`: the (up to 3) strongest spectral lines, strongest first.
    pub fn peak_freqs(axis: &str) -> String {
        format!("peak_freqs_{axis}_hz")
    }
    /// `peak_shares_x`: each of those lines' share of the oscillation's power.
    pub fn peak_shares(axis: &str) -> String {
        format!("peak_shares_{axis}")
    }
    /// `period_x`: the period of the stroboscopic section in forcing periods (null: no
    /// stroboscopic section, or no period ≤ 16 repeats).
    pub fn period(axis: &str) -> String {
        format!("period_{axis}")
    }
}

/// `series`: one row per case and recorded sample, after `case_id` and `t_s`.
pub mod series {
    /// The platform's elastic state in the recorder's order: displacements, rotations,
    /// velocities, angular velocities (the Duffing model fills `x_m` and `vx_m_s`).
    pub const STATE: [&str; 12] = [
        "x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad", "vx_m_s", "vy_m_s", "vz_m_s",
        "wx_rad_s", "wy_rad_s", "wz_rad_s",
    ];
    use crate::case::record::{SERIES_COLUMNS, VELOCITY_OFFSET};

    // The recorder's row is t, then these: one name per recorded quantity.
    const _: () = assert!(1 + STATE.len() == SERIES_COLUMNS);

    /// The displacement column of `axis` (`x` → `x_m`).
    pub fn displacement(axis: &str) -> Option<&'static str> {
        let i = super::AXES.iter().position(|a| *a == axis)?;
        Some(STATE[i])
    }

    /// The velocity column that belongs to a displacement or rotation column (`x_m` →
    /// `vx_m_s`, `rx_rad` → `wx_rad_s`).
    pub fn velocity_of(column: &str) -> Option<&'static str> {
        let i = STATE[..VELOCITY_OFFSET].iter().position(|c| *c == column)?;
        Some(STATE[i + VELOCITY_OFFSET])
    }
}

/// `limbs`: one row per case and limb.
pub mod limbs {
    pub const LIMB: &str = "limb";
    /// Each extreme and when it happened, in `LimbExtremes` order.
    pub const EXTREMES: [&str; 14] = [
        "max_tension_n",
        "max_tension_time_s",
        "max_compression_n",
        "max_compression_time_s",
        "min_buckling_margin",
        "min_buckling_margin_time_s",
        "max_stress_pa",
        "max_stress_time_s",
        "max_shear_stress_pa",
        "max_shear_stress_time_s",
        "max_equivalent_stress_pa",
        "max_equivalent_stress_time_s",
        "min_yield_margin",
        "min_yield_margin_time_s",
    ];
    pub const FIRST_YIELD_TIME_S: &str = "first_yield_time_s";
}

/// `sections`: one row per Poincaré point.
pub mod sections {
    pub const SECTION: &str = "section";
    pub const K: &str = "k";
    pub const VALUE: &str = "value";
    pub const VELOCITY: &str = "velocity";
}

/// `lyapunov`: the running λ₁ at each counted renormalisation.
pub mod lyapunov {
    pub const LLE_PER_S: &str = super::cases::LLE_PER_S;
    /// With k > 1 vectors: all k running exponents (a list), 1/s.
    pub const SPECTRUM_PER_S: &str = "spectrum_per_s";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_coordinate_finds_its_own_velocity() {
        for (i, axis) in AXES.iter().enumerate() {
            let d = series::displacement(axis).unwrap();
            let (dc, vc) = crate::case::record::recorded_columns(i);
            assert_eq!(series::STATE[dc - 1], d);
            assert_eq!(Some(series::STATE[vc - 1]), series::velocity_of(d));
            assert_eq!(series::STATE[vc - 1], format!("v{axis}_m_s"));
        }
        assert_eq!(series::velocity_of("rx_rad"), Some("wx_rad_s"));
        assert_eq!(series::velocity_of("vx_m_s"), None);
    }
}
