//! Validated `[indicators]` and `[output]` settings (MODEL.md §9). They shape what is
//! computed and written for each case, not the simulated physics, so they are not part
//! of a case's identity (but they are part of the study hash).

use super::error::StudyError;
use super::params::ModelKind;
use super::schema::{RawIndicators, RawOutput, RawSection};
use super::source::{KeyPath, SourceMap};

/// Largest-Lyapunov-exponent settings.
#[derive(Debug, Clone, PartialEq)]
pub struct LyapunovSettings {
    /// Propagate tangent vectors (default true).
    pub enabled: bool,
    /// Number of exponents k (1).
    pub vectors: usize,
    /// Steps between renormalisations (10).
    pub renorm_steps: usize,
    /// Time before the logarithms are summed, s; `None`: each case's own default,
    /// min(2/(ζ₁ω₁), duration/2) (MODEL.md §9, `chaos::convergence::default_transient`).
    pub transient: Option<f64>,
    /// Also run a perturbed twin trajectory (false).
    pub twin: bool,
    /// Twin separation relative to the state norm (1e−8).
    pub d0: f64,
    /// Also estimate from the output series, Rosenstein (true).
    pub series: bool,
}

/// A configured section and the time before which its points are left out.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionSetting {
    pub spec: SectionSpec,
    /// Points before this time are not written, s (`after`; none: every point).
    pub after: Option<f64>,
}

/// A Poincaré section.
#[derive(Debug, Clone, PartialEq)]
pub enum SectionSpec {
    /// Local maxima of a coordinate (its velocity crosses zero downwards).
    VelocityZero { coordinate: String },
    /// Crossings of `coordinate = level` in a direction.
    Hyperplane {
        coordinate: String,
        level: f64,
        direction: Direction,
    },
    /// The state every `period` s; `None`: the forcing period 2π/Ω (Duffing only).
    Stroboscopic { period: Option<f64> },
}

pub use crate::chaos::sections::Direction;

#[derive(Debug, Clone, PartialEq)]
pub struct Indicators {
    pub lyapunov: LyapunovSettings,
    pub sections: Vec<SectionSetting>,
    /// Random c values of the 0–1 test (100).
    pub zero_one_c_count: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// Write the series every this many steps (10).
    pub every: usize,
    /// Write the platform series at all (true).
    pub series: bool,
}

/// The coordinates a model's sections and series know.
pub fn coordinates(model: ModelKind) -> &'static [&'static str] {
    match model {
        ModelKind::Mechanism => &["x", "y", "z", "rx", "ry", "rz"],
        ModelKind::Duffing => &["x"],
    }
}

fn count(
    source: &SourceMap,
    key: KeyPath,
    value: Option<i64>,
    default: usize,
    max: i64,
) -> Result<usize, StudyError> {
    match value {
        None => Ok(default),
        Some(n) if (1..=max).contains(&n) => Ok(n as usize),
        Some(n) => Err(StudyError::at(source, &key, format!("{n} is out of range"))
            .valid(format!("an integer from 1 to {max}"))),
    }
}

pub fn read_indicators(
    source: &SourceMap,
    model: ModelKind,
    raw: Option<&RawIndicators>,
) -> Result<Indicators, StudyError> {
    let at = KeyPath::default().key("indicators");
    let lya = raw.and_then(|r| r.lyapunov.as_ref());
    let lk = at.clone().key("lyapunov");
    let transient = lya.and_then(|l| l.transient);
    if let Some(transient) = transient.filter(|t| !(t.is_finite() && *t >= 0.0)) {
        return Err(StudyError::at(
            source,
            &lk.clone().key("transient"),
            format!("{transient} s"),
        )
        .valid("a time ≥ 0 in s, shorter than simulation.duration"));
    }
    let d0 = lya.and_then(|l| l.d0).unwrap_or(1e-8);
    if !(d0 > 0.0 && d0 < 1e-2) {
        return Err(
            StudyError::at(source, &lk.clone().key("d0"), format!("{d0}"))
                .valid("a relative separation in (0, 0.01), e.g. 1e-8"),
        );
    }
    let lyapunov = LyapunovSettings {
        enabled: lya.and_then(|l| l.enabled).unwrap_or(true),
        vectors: count(
            source,
            lk.clone().key("vectors"),
            lya.and_then(|l| l.vectors),
            1,
            64,
        )?,
        renorm_steps: count(
            source,
            lk.clone().key("renorm_steps"),
            lya.and_then(|l| l.renorm_steps),
            10,
            1_000_000,
        )?,
        transient,
        twin: lya.and_then(|l| l.twin).unwrap_or(false),
        d0,
        series: lya.and_then(|l| l.series).unwrap_or(true),
    };
    let sections = match raw.and_then(|r| r.sections.as_ref()) {
        None => match model {
            ModelKind::Mechanism => ["x", "y", "z"]
                .map(|c| SectionSetting {
                    spec: SectionSpec::VelocityZero {
                        coordinate: c.into(),
                    },
                    after: None,
                })
                .to_vec(),
            ModelKind::Duffing => vec![SectionSetting {
                spec: SectionSpec::Stroboscopic { period: None },
                after: None,
            }],
        },
        Some(list) => list
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let at = at.clone().key("sections").index(i);
                let after = match s.after {
                    Some(a) if !(a.is_finite() && a >= 0.0) => {
                        return Err(StudyError::at(
                            source,
                            &at.clone().key("after"),
                            format!("after = {a} s"),
                        )
                        .valid("a time ≥ 0 in s: the section's points before it are left out"));
                    }
                    a => a,
                };
                Ok(SectionSetting {
                    spec: read_section(source, model, at, s)?,
                    after,
                })
            })
            .collect::<Result<_, _>>()?,
    };
    let zero_one_c_count = count(
        source,
        at.key("zero_one").key("c_count"),
        raw.and_then(|r| r.zero_one.as_ref())
            .and_then(|z| z.c_count),
        100,
        10_000,
    )?;
    Ok(Indicators {
        lyapunov,
        sections,
        zero_one_c_count,
    })
}

fn read_section(
    source: &SourceMap,
    model: ModelKind,
    at: KeyPath,
    raw: &RawSection,
) -> Result<SectionSpec, StudyError> {
    const KINDS: [&str; 3] = ["velocity-zero", "hyperplane", "stroboscopic"];
    let coords = coordinates(model);
    let coordinate = || -> Result<String, StudyError> {
        let key = at.clone().key("coordinate");
        match raw.coordinate.as_deref() {
            Some(c) if coords.contains(&c) => Ok(c.to_string()),
            Some(c) => Err(
                StudyError::at(source, &key, format!("unknown coordinate \"{c}\""))
                    .valid(format!("one of {}", coords.join(", ")))
                    .suggest(c, coords.iter().copied()),
            ),
            None => Err(StudyError::at(
                source,
                &at,
                format!("a {} section needs `coordinate`", raw.kind),
            )
            .valid(format!("one of {}", coords.join(", ")))),
        }
    };
    match raw.kind.as_str() {
        "velocity-zero" => Ok(SectionSpec::VelocityZero {
            coordinate: coordinate()?,
        }),
        "hyperplane" => {
            let direction = match raw.direction.as_deref() {
                None | Some("up") => Direction::Up,
                Some("down") => Direction::Down,
                Some("both") => Direction::Both,
                Some(d) => {
                    return Err(StudyError::at(
                        source,
                        &at.clone().key("direction"),
                        format!("unknown direction \"{d}\""),
                    )
                    .valid("\"up\", \"down\" or \"both\""));
                }
            };
            let level = raw.level.unwrap_or(0.0);
            if !level.is_finite() {
                return Err(StudyError::at(
                    source,
                    &at.clone().key("level"),
                    "level is not finite",
                )
                .valid("a finite number"));
            }
            Ok(SectionSpec::Hyperplane {
                coordinate: coordinate()?,
                level,
                direction,
            })
        }
        "stroboscopic" => match (raw.period, model) {
            (Some(p), _) if p > 0.0 && p.is_finite() => {
                Ok(SectionSpec::Stroboscopic { period: Some(p) })
            }
            (Some(p), _) => {
                Err(
                    StudyError::at(source, &at.clone().key("period"), format!("period {p} s"))
                        .valid("a period > 0 in s"),
                )
            }
            (None, ModelKind::Duffing) => Ok(SectionSpec::Stroboscopic { period: None }),
            (None, ModelKind::Mechanism) => Err(StudyError::at(
                source,
                &at,
                "a stroboscopic section of the mechanism needs `period`",
            )
            .valid("period = T in s (the mechanism has no forcing period)")),
        },
        other => Err(StudyError::at(
            source,
            &at.clone().key("kind"),
            format!("unknown section kind \"{other}\""),
        )
        .valid(KINDS.join(", "))
        .suggest(other, KINDS)),
    }
}

pub fn read_output(source: &SourceMap, raw: Option<&RawOutput>) -> Result<Output, StudyError> {
    let at = KeyPath::default().key("output");
    Ok(Output {
        every: count(
            source,
            at.key("every"),
            raw.and_then(|r| r.every),
            10,
            1_000_000_000,
        )?,
        series: raw.and_then(|r| r.series).unwrap_or(true),
    })
}
