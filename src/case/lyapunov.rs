//! What rides along a case's integration for λ₁ (MODEL.md §9): its tangent vectors and
//! twin, seeded from the case id, and the estimate they give with its status and error.

use super::result::Lyapunov;
use crate::chaos::convergence;
use crate::solve::tangent::{TangentSettings, Tangents};
use crate::solve::twin::{Twin, TwinSettings};
use crate::study::ResolvedCase;
use crate::study::settings::LyapunovSettings;

/// A case's seed: its id read as hex.
pub fn seed_of(case: &ResolvedCase) -> u64 {
    u64::from_str_radix(&case.case_id, 16).expect("a case id is 16 hex digits")
}

/// The tangent settings of a case, its seed from the case id.
pub(super) fn tangents_for(
    case: &ResolvedCase,
    lyapunov: &LyapunovSettings,
    n_dof: usize,
    transient: f64,
) -> Option<Tangents> {
    let l = lyapunov;
    l.enabled.then(|| {
        Tangents::new(
            n_dof,
            l.vectors,
            TangentSettings {
                renorm_steps: l.renorm_steps as u64,
                transient,
                seed: seed_of(case),
            },
        )
    })
}

/// The twin of a case when `lyapunov.twin` asks for it, seeded like the tangents.
pub(super) fn twin_for(
    case: &ResolvedCase,
    lyapunov: &LyapunovSettings,
    n_dof: usize,
    transient: f64,
) -> Option<Twin> {
    let l = lyapunov;
    (l.enabled && l.twin).then(|| {
        Twin::new(
            n_dof,
            TwinSettings {
                renorm_steps: l.renorm_steps as u64,
                transient,
                d0: l.d0,
                seed: seed_of(case),
            },
        )
    })
}

/// λ₁, its status by the rule of `chaos::convergence` and its batch-means error.
pub(super) fn lyapunov_of(t: &Tangents, twin: Option<&Twin>, transient_s: f64) -> Lyapunov {
    let lle = t.estimate();
    let n = t.growth_logs.len();
    let interval = if n > 0 { t.window() / n as f64 } else { 0.0 };
    let status = convergence::status(lle, n, interval, &t.running);
    let note = convergence::explain(status, lle, n, interval, &t.running);
    let twin_per_s = twin.and_then(Twin::estimate);
    let note = match (twin.is_some() && twin_per_s.is_none(), note) {
        (true, Some(n)) => Some(format!("{n}; twin: no window counted")),
        (true, None) => Some("twin: no window counted".to_string()),
        (false, n) => n,
    };
    Lyapunov {
        lle_per_s: lle,
        status,
        standard_error: convergence::batch_means(&t.growth_logs, interval),
        note,
        transient_s,
        window_s: t.window(),
        running: t.running.clone(),
        spectrum: t.exponents(),
        running_spectrum: t.running_spectrum.clone(),
        twin_per_s,
    }
}
