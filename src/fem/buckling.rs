//! Where a buckling mode lives: the share of its squared amplitude in each limb's own
//! DOFs and in the platform's translation, tilt (θy, θz) and twist (θx, about the base
//! normal x) — the words of a `buckled` case's message.

use super::model::MechanismModel;

/// Shares (summing to 1) of a mode's squared amplitude.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeSplit {
    /// Limbs 1–5.
    pub limbs: Vec<f64>,
    pub platform_translation: f64,
    pub platform_tilt: f64,
    pub platform_twist: f64,
}

impl ModeSplit {
    pub fn of(model: &MechanismModel, mode: &[f64]) -> ModeSplit {
        let total: f64 = mode
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .max(f64::MIN_POSITIVE);
        let share = |r: std::ops::Range<usize>| mode[r].iter().map(|x| x * x).sum::<f64>() / total;
        let layout = &model.layout;
        let p = layout.platform().start;
        ModeSplit {
            limbs: (0..layout.limbs.len())
                .map(|i| share(layout.limb(i)))
                .collect(),
            platform_translation: share(p..p + 3),
            platform_tilt: share(p + 4..p + 6),
            platform_twist: share(p + 3..p + 4),
        }
    }

    /// "limb 1 62 %, platform twist 30 %, …": the parts holding ≥ 5 %, largest first.
    pub fn words(&self) -> String {
        let mut parts: Vec<(String, f64)> = self
            .limbs
            .iter()
            .enumerate()
            .map(|(i, &s)| (format!("limb {}", i + 1), s))
            .collect();
        parts.push(("platform translation".into(), self.platform_translation));
        parts.push(("platform tilt".into(), self.platform_tilt));
        parts.push(("platform twist".into(), self.platform_twist));
        parts.sort_by(|a, b| b.1.total_cmp(&a.1));
        parts
            .iter()
            .filter(|(_, s)| *s >= 0.05)
            .map(|(name, s)| format!("{name} {:.0} %", 100.0 * s))
            .collect::<Vec<_>>()
            .join(", ")
    }
}
