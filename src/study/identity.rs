//! What names a case: its stable id (a hash of the physics it simulates, independent of
//! how the study was written) and its human label from the parameters the study varies.

use super::params::{CaseParams, ModelKind};
use super::registry::{Identity, Registry, applicable};
use super::value::Value;
use crate::fem::damping::DampingMode;
use crate::mechanism::presets::Material;

/// The stable id of a case: BLAKE3 of its canonical physics — every parameter that
/// changes the simulated motion, with names resolved to what they mean (the material's
/// E, G, ρ; the trajectory's exact jets at every step time; fixed-frequency damping as
/// a_M, a_K) — so the
/// same physical case has the same id in any study, however it was written. Solver
/// choice, validity thresholds, indicator and output settings are not part of it.
pub fn case_id(p: &CaseParams, material: Option<&Material>, motion: Option<&str>) -> String {
    let mut text = format!("kedsweep-case-v1\nmodel={}\n", p.model.name());
    for param in applicable(p) {
        let by_value = match param.identity {
            Identity::Value => true,
            Identity::Rayleigh => p.damping.mode == DampingMode::Modal,
            Identity::Resolved | Identity::Excluded | Identity::Limit => false,
        };
        if !by_value {
            continue;
        }
        let value = if param.path == "simulation.gravity" {
            // The vector in effect: a magnitude set over it is the same physics as the
            // vector it gives.
            Value::Reals(p.simulation.effective_gravity().to_vec())
        } else {
            param.get(p)
        };
        text.push_str(&format!("{}={}\n", param.path, value.canonical()));
    }
    if p.model == ModelKind::Mechanism {
        if let Some((a_m, a_k)) = p.damping.coefficients() {
            text.push_str(&format!(
                "damping={},{}\n",
                Value::Real(a_m).canonical(),
                Value::Real(a_k).canonical()
            ));
        }
    }
    if let Some(m) = material {
        let r = |x: f64| Value::Real(x).canonical();
        text.push_str(&format!(
            "material={},{},{},{}\n",
            r(m.youngs_modulus),
            r(m.shear_modulus),
            r(m.density),
            r(m.yield_strength)
        ));
    }
    if let Some(motion) = motion {
        text.push_str(&format!("motion={motion}\n"));
    }
    blake3::hash(text.as_bytes()).to_hex()[..16].to_string()
}

/// Formats with `decimals` if that is exact, else like [`short`].
fn fixed_or_short(x: f64, decimals: usize) -> String {
    let fixed = format!("{x:.decimals$}");
    if fixed.parse::<f64>() == Ok(x) {
        fixed
    } else {
        short(x)
    }
}

/// The shortest exact form if it is short, else 4 significant digits (labels are for
/// people; the case id is the exact identity).
fn short(x: f64) -> String {
    let exact = format!("{x}");
    if exact.len() <= 8 {
        return exact;
    }
    let digits = (3 - x.abs().log10().floor() as i64).max(0) as usize;
    let fixed = format!("{x:.digits$}");
    if fixed.len() <= 10 {
        fixed
    } else {
        format!("{x:.3e}")
    }
}

/// The label of a case: `trajectory-material-dD-mM` for the mechanism, `duffing` for the
/// Duffing model, then `-name=value` for every other parameter the study varies.
pub fn label(registry: &Registry, p: &CaseParams, varied: &[usize]) -> String {
    let m = &p.mechanism;
    let mut label = match p.model {
        ModelKind::Mechanism => format!(
            "{}-{}-d{}-m{}",
            m.trajectory,
            m.material,
            fixed_or_short(m.diameter, 3),
            fixed_or_short(m.platform_mass, 2)
        ),
        ModelKind::Duffing => "duffing".to_string(),
    };
    for &i in varied {
        let param = registry.param(i);
        if ["trajectory", "material", "diameter", "platform_mass"].contains(&param.path) {
            continue;
        }
        let name = param.path.rsplit('.').next().unwrap_or(param.path);
        let value = match param.get(p) {
            Value::Text(s) => s,
            Value::Real(x) => short(x),
            other => other.to_string().replace(' ', ""),
        };
        label.push_str(&format!("-{name}={value}"));
    }
    label
}
