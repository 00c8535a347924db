//! The colours of the maps: one categorical colour per regime (Okabe–Ito, colour-blind
//! safe; the cases that did not run through or left the model's validity in greys and
//! black, never in a colour that reads as a motion), and the diverging scale of λ₁,
//! centred on 0, in discrete steps.

use plotters::style::RGBColor;

/// The colour of a regime word (`map::cases::regime`, or a status).
pub fn regime_colour(regime: &str) -> RGBColor {
    match regime {
        "chaotic" => RGBColor(213, 94, 0),
        "quasi-periodic" => RGBColor(0, 158, 115),
        "periodic" | "period 1" => RGBColor(0, 114, 178),
        "period 2" => RGBColor(86, 180, 233),
        r if r.starts_with("period") => RGBColor(0, 60, 110),
        "regular" => RGBColor(240, 228, 66),
        "decaying" => RGBColor(204, 121, 167),
        "unstable" => RGBColor(230, 159, 0),
        "outside validity" => RGBColor(120, 120, 120),
        "failed" | "diverged" | "timeout" => RGBColor(0, 0, 0),
        "buckled" => RGBColor(70, 70, 70),
        "missing" => RGBColor(255, 255, 255),
        _ => RGBColor(200, 200, 200), // undecided
    }
}

/// The legend entry a regime is listed under: the periods ≥ 3 share one colour and one
/// entry, and a periodic motion without a measured period shares period 1's.
pub fn legend_group(regime: &str) -> String {
    match regime
        .strip_prefix("period ")
        .and_then(|p| p.parse::<f64>().ok())
    {
        Some(p) if p >= 3.0 => "period ≥ 3".into(),
        Some(_) => regime.into(),
        None if regime == "periodic" => "period 1".into(),
        None => regime.into(),
    }
}

/// The order regimes are listed in a legend: motions from simple to complex, then the
/// cases that cannot be read as motion.
pub fn legend_rank(regime: &str) -> (usize, String) {
    let rank = match regime {
        "decaying" => 0,
        "regular" => 1,
        "periodic" => 2,
        r if r.starts_with("period") => 3,
        "quasi-periodic" => 4,
        "chaotic" => 5,
        "unstable" => 6,
        "undecided" => 7,
        "outside validity" => 8,
        "buckled" => 9,
        "diverged" => 10,
        "failed" => 11,
        "timeout" => 12,
        _ => 13,
    };
    // "period 2" before "period 10".
    let number = regime
        .strip_prefix("period ")
        .and_then(|p| p.parse::<f64>().ok())
        .map_or(String::new(), |p| format!("{p:08.1}"));
    (rank, number + regime)
}

/// Steps of the diverging scale on each side of 0.
pub const STEPS: usize = 8;

/// The colour of λ in a scale of ±`limit`: blue below 0, white at 0, red above, in
/// `STEPS` discrete levels per side (a palette PNG keeps them exact).
pub fn diverging(lambda: f64, limit: f64) -> RGBColor {
    let blue = (33.0, 102.0, 172.0);
    let red = (178.0, 24.0, 43.0);
    let s = (lambda / limit).clamp(-1.0, 1.0);
    let level = ((s.abs() * STEPS as f64).ceil() / STEPS as f64).min(1.0);
    let end = if s < 0.0 { blue } else { red };
    let mix = |a: f64| (255.0 + (a - 255.0) * level).round() as u8;
    RGBColor(mix(end.0), mix(end.1), mix(end.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_is_white_at_zero_and_saturates_at_the_limit() {
        assert_eq!(diverging(0.0, 1.0), RGBColor(255, 255, 255));
        assert_eq!(diverging(1.0, 1.0), RGBColor(178, 24, 43));
        assert_eq!(diverging(-5.0, 1.0), RGBColor(33, 102, 172));
        // Symmetric in the lightness: ±λ are equally far from white.
        let (a, b) = (diverging(0.3, 1.0), diverging(-0.3, 1.0));
        assert!(a.0 > a.2 && b.2 > b.0);
        assert!(legend_rank("period 2") < legend_rank("period 10"));
        assert!(legend_rank("chaotic") < legend_rank("failed"));
        assert_eq!(legend_group("period 7"), "period ≥ 3");
        assert_eq!(legend_group("periodic"), "period 1");
        assert_eq!(
            regime_colour(&legend_group("period 7")),
            regime_colour("period 7")
        );
    }
}
