//! The paper's Figs. 3–11 as data: for each figure its trajectory, the two cases it
//! compares (by material, limb diameter and platform mass), the paper's words, and the
//! claims those words make, in a form the indicators can be held against.

/// A motion class as the paper names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    Chaotic,
    QuasiPeriodic,
    Periodic,
    /// "regular": periodic or quasi-periodic (or a decaying transient), not chaotic.
    Regular,
}

impl Motion {
    pub fn word(self) -> &'static str {
        match self {
            Motion::Chaotic => "chaotic",
            Motion::QuasiPeriodic => "quasi-periodic",
            Motion::Periodic => "periodic",
            Motion::Regular => "regular",
        }
    }
}

/// How strong the paper says a parameter's effect on the phase diagram is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strength {
    /// "a certain effect"
    Certain,
    /// "an obvious effect / influence"
    Obvious,
    /// "a very obvious effect"
    VeryObvious,
}

impl Strength {
    pub fn words(self) -> &'static str {
        match self {
            Strength::Certain => "a certain effect",
            Strength::Obvious => "an obvious effect",
            Strength::VeryObvious => "a very obvious effect",
        }
    }

    /// Our reading of the words: the smallest relative change of the vibration's RMS
    /// amplitude (largest over x, y, z) that the claim needs.
    pub fn threshold(self) -> f64 {
        match self {
            Strength::Certain => 0.05,
            Strength::Obvious => 0.20,
            Strength::VeryObvious => 0.50,
        }
    }
}

/// One checkable statement of a figure's text.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Claim {
    /// The motion along `axis` (0 = x, 1 = y, 2 = z) is of this class, for both cases
    /// (`variant: None`) or for one of them.
    Motion {
        axis: usize,
        variant: Option<usize>,
        motion: Motion,
    },
    /// The compared parameter changes the phase diagram this much.
    Effect(Strength),
}

/// One of the two cases of a figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variant {
    /// Legend text, e.g. "aluminium" or "d = 10 mm".
    pub legend: &'static str,
    pub material: &'static str,
    pub diameter_m: f64,
    pub platform_mass_kg: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figure {
    pub number: usize,
    pub trajectory: &'static str,
    /// What the two cases differ in ("material of the limbs", …).
    pub compares: &'static str,
    pub variants: [Variant; 2],
    /// The paper's sentences about the figure (Section 4).
    pub words: &'static str,
    pub claims: &'static [Claim],
}

impl Figure {
    pub fn file_name(&self) -> String {
        format!("fig{:02}.png", self.number)
    }
}

const fn variant(
    legend: &'static str,
    material: &'static str,
    diameter_m: f64,
    platform_mass_kg: f64,
) -> Variant {
    Variant {
        legend,
        material,
        diameter_m,
        platform_mass_kg,
    }
}

const MATERIAL: [Variant; 2] = [
    variant("steel", "steel", 0.020, 36.64),
    variant("aluminium", "aluminium", 0.020, 36.64),
];
const DIAMETER: [Variant; 2] = [
    variant("d = 10 mm", "steel", 0.010, 36.64),
    variant("d = 40 mm", "steel", 0.040, 36.64),
];
const MASS: [Variant; 2] = [
    variant("m0 = 36 kg", "steel", 0.020, 36.0),
    variant("m0 = 105 kg", "steel", 0.020, 105.0),
];

const fn motion(axis: usize, motion: Motion) -> Claim {
    Claim::Motion {
        axis,
        variant: None,
        motion,
    }
}

const fn motion_of(axis: usize, variant: usize, motion: Motion) -> Claim {
    Claim::Motion {
        axis,
        variant: Some(variant),
        motion,
    }
}

const X_CHAOTIC_YZ_QUASI: [Claim; 4] = [
    motion(0, Motion::Chaotic),
    motion(1, Motion::QuasiPeriodic),
    motion(2, Motion::QuasiPeriodic),
    Claim::Effect(Strength::Certain),
];
const X_CHAOTIC_YZ_PERIODIC: [Claim; 4] = [
    motion(0, Motion::Chaotic),
    motion(1, Motion::Periodic),
    motion(2, Motion::Periodic),
    Claim::Effect(Strength::VeryObvious),
];

const WORDS_3_9: &str = "the motion in the x-axis direction is irregular and bounded, so its movement is in the form of chaotic motion, the motion in the y-axis direction is regular and cyclical, but it has diffusion in the local scope, so its movement is in the form of quasi-periodic motion, the motion in the z-axis direction is also in the form of quasi-periodic motion. […] the different material of driving limbs have a certain effect on the phase diagram.";
const WORDS_5_11: &str = "the motion in the x-axis direction is chaotic motion, the motion in the y-axis and z-axis direction are periodic motion. The motion of 4-UPS-UPU high-speed spatial parallel mechanism is chaotic motion, and the different mass of the moving platform have a very obvious effect on the phase diagram.";

/// The nine figures, in the paper's order.
pub const FIGURES: [Figure; 9] = [
    Figure {
        number: 3,
        trajectory: "eq21",
        compares: "material of the limbs",
        variants: MATERIAL,
        words: WORDS_3_9,
        claims: &X_CHAOTIC_YZ_QUASI,
    },
    Figure {
        number: 4,
        trajectory: "eq21",
        compares: "diameter of the limbs",
        variants: DIAMETER,
        words: "the diameter of driving limbs have a certain effect on the phase diagram.",
        claims: &[Claim::Effect(Strength::Certain)],
    },
    Figure {
        number: 5,
        trajectory: "eq21",
        compares: "mass of the moving platform",
        variants: MASS,
        words: WORDS_5_11,
        claims: &X_CHAOTIC_YZ_PERIODIC,
    },
    Figure {
        number: 6,
        trajectory: "eq22",
        compares: "material of the limbs",
        variants: MATERIAL,
        words: "the motion in the x-axis direction is irregular and bounded, so its movement is in the form of chaotic motion, the motion in the y-axis direction has the excessive trend from periodic motion to chaotic motion, so its movement is in the form of quasi-periodic motion, when the material of driving limbs is steel, the motion in the z-axis direction is regular, when the material of driving limbs is aluminum, the motion in the z-axis direction is chaotic motion. And as shown in Fig. 6, the different material of driving limbs have an obvious influence on the phase diagram.",
        claims: &[
            motion(0, Motion::Chaotic),
            motion(1, Motion::QuasiPeriodic),
            motion_of(2, 0, Motion::Regular),
            motion_of(2, 1, Motion::Chaotic),
            Claim::Effect(Strength::Obvious),
        ],
    },
    Figure {
        number: 7,
        trajectory: "eq22",
        compares: "diameter of the limbs",
        variants: DIAMETER,
        words: "the different diameter of driving limbs have an obvious effect on the phase diagram.",
        claims: &[Claim::Effect(Strength::Obvious)],
    },
    Figure {
        number: 8,
        trajectory: "eq22",
        compares: "mass of the moving platform",
        variants: MASS,
        words: "the motion in the x-axis direction is chaotic motion, the motion in the y-axis direction is quasi-periodic motion, when the mass of the moving platform is 105 kg, the motion in the z-axis direction is regular, when the mass of the moving platform is 36 kg, the motion in the z-axis direction is chaotic motion.",
        claims: &[
            motion(0, Motion::Chaotic),
            motion(1, Motion::QuasiPeriodic),
            motion_of(2, 1, Motion::Regular),
            motion_of(2, 0, Motion::Chaotic),
        ],
    },
    Figure {
        number: 9,
        trajectory: "eq23",
        compares: "material of the limbs",
        variants: MATERIAL,
        words: WORDS_3_9,
        claims: &X_CHAOTIC_YZ_QUASI,
    },
    Figure {
        number: 10,
        trajectory: "eq23",
        compares: "diameter of the limbs",
        variants: DIAMETER,
        words: "the diameter of driving limbs have a certain effect on the phase diagram.",
        claims: &[Claim::Effect(Strength::Certain)],
    },
    Figure {
        number: 11,
        trajectory: "eq23",
        compares: "mass of the moving platform",
        variants: MASS,
        words: WORDS_5_11,
        claims: &X_CHAOTIC_YZ_PERIODIC,
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_paper_case_is_in_one_material_diameter_or_mass_pair() {
        // The 18 cases of studies/paper.toml: 3 trajectories × (steel, aluminium,
        // d10, d40, m36, m105); each figure picks two of one trajectory.
        let mut seen = std::collections::BTreeSet::new();
        for f in &FIGURES {
            for v in f.variants {
                let key = (
                    f.trajectory,
                    v.material,
                    (v.diameter_m * 1e3) as i64,
                    (v.platform_mass_kg * 100.0) as i64,
                );
                assert!(seen.insert(key), "Fig. {} repeats a case", f.number);
            }
        }
        assert_eq!(seen.len(), 18);
        assert_eq!(FIGURES.map(|f| f.number), [3, 4, 5, 6, 7, 8, 9, 10, 11]);
    }
}
