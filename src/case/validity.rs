//! Whether a finished mechanism case stayed where the model holds (docs/MODEL.md §4):
//! platform-joint displacement and platform rotation within their limits, and no limb
//! yielded (the model is elastic: a yielded limb makes the computed motion one that
//! cannot happen). Each limit passed is a reason in words, for the cases table and the
//! reproduction verdicts.

use super::result::{CaseResult, Status};
use crate::study::ResolvedCase;

/// Whether a mechanism case stayed inside the model's validity (MODEL.md §4): joint
/// displacement, platform rotation, and no limb yielded (the model is elastic).
pub struct Validity {
    pub min_yield_margin: f64,
    /// (time, limb 1–5) of the first yield.
    pub first_yield: Option<(f64, usize)>,
    /// Each limit passed, in words.
    pub reasons: Vec<String>,
}

impl Validity {
    pub fn of(case: &ResolvedCase, r: &CaseResult) -> Validity {
        let p = &case.params.mechanism;
        let rec = &r.record;
        let yield_strength = case.material.map_or(f64::NAN, |m| m.yield_strength);
        let min_yield_margin = rec
            .limbs
            .iter()
            .map(|l| l.min_yield_margin(yield_strength))
            .fold(f64::INFINITY, f64::min);
        let first_yield = rec.first_yield().map(|(limb, t)| (t, limb));
        let mut reasons = Vec::new();
        if rec.max_joint_displacement_ratio > p.validity_limit {
            reasons.push(format!(
                "joint displacement {:.2} % of the shortest limb > {:.2} %",
                100.0 * rec.max_joint_displacement_ratio,
                100.0 * p.validity_limit
            ));
        }
        if rec.max_rotation_rad > p.rotation_limit {
            reasons.push(format!(
                "platform rotation {:.3} rad > {:.3} rad",
                rec.max_rotation_rad, p.rotation_limit
            ));
        }
        if let Some((t, limb)) = first_yield {
            let l = &rec.limbs[limb - 1];
            reasons.push(format!(
                "limb {limb} yields at {t:.4} s (σ_eq up to {:.0} MPa, σ_y {:.0} MPa)",
                l.max_equivalent_stress_pa / 1e6,
                yield_strength / 1e6
            ));
        }
        Validity {
            min_yield_margin,
            first_yield,
            reasons,
        }
    }

    pub fn valid(&self, status: Status) -> bool {
        status == Status::Ok && self.reasons.is_empty()
    }
}
