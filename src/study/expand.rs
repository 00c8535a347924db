//! Grid expansion: `[[grid]]` blocks (each a factorial product, in file order, the last
//! axis varying fastest), then `[[case]]` entries, then `[sample]` draws — as lists of
//! parameter assignments over the study's base parameters. Counted before built, so
//! an oversized grid is refused before it takes memory.

use super::axis::{self, Axis, Span, flatten, read_span};
use super::error::StudyError;
use super::linked;
use super::registry::{Check, Registry};
use super::source::{KeyPath, SourceMap};
use super::value::Value;
use crate::rng::SplitMix64;

/// One parameter set by a grid, case or sample, with where it was written.
#[derive(Debug, Clone)]
pub struct Assignment {
    pub param: usize,
    pub value: Value,
    pub origin: KeyPath,
}

/// The default cap on the number of cases (`--max-cases` raises it).
pub const DEFAULT_MAX_CASES: u64 = 1_000_000;

fn lookup(
    source: &SourceMap,
    registry: &Registry,
    at: &KeyPath,
    name: &str,
) -> Result<usize, StudyError> {
    if let Some((i, _)) = registry.find(name) {
        return Ok(i);
    }
    if let Some(why) = not_an_axis(name) {
        return Err(StudyError::at(
            source,
            at,
            format!("`{name}` cannot be swept: {why}"),
        )
        .valid("one value per study in its own section; parameters that can be swept are listed in the README (\"Parameters\")"));
    }
    let error = StudyError::at(source, at, format!("unknown parameter `{name}`"))
        .valid("trajectory, material, diameter, platform_mass, or a dotted path such as simulation.dt, damping.ratio, duffing.forcing_amplitude, trajectories.NAME.PARAMETER (see the README's parameter list)");
    // A bare name of a parameter with a section (`duration` → `simulation.duration`).
    let dotted = format!(".{name}");
    match registry
        .all_names()
        .into_iter()
        .find(|n| n.ends_with(&dotted))
    {
        Some(home) => Err(error.suggesting(home)),
        None => Err(error.suggest(name, registry.all_names())),
    }
}

/// Why a setting that is no case parameter cannot be an axis, if `name` is one.
fn not_an_axis(name: &str) -> Option<&'static str> {
    let section = name.split('.').next().unwrap_or(name);
    match section {
        "indicators" | "lyapunov" | "sections" => Some(
            "indicator settings are computed from a case's simulated motion and stay outside the case id, so cases that differ only in them would be one case; set them in [indicators] once per study, and compare settings with `kedsweep analyze` on one run's series",
        ),
        "output" => Some(
            "output settings say what is written, not what is simulated, and stay outside the case id; set them in [output] once per study",
        ),
        "name" | "description" | "model" => Some("it names the study, not a case"),
        "grid" | "case" | "sample" | "materials" => {
            Some("it is a table of the study, not a parameter")
        }
        _ => None,
    }
}

/// The number of cases all blocks give before duplicates are removed.
pub fn count(grid: &[toml::Table], cases: usize, sample: Option<u64>) -> u128 {
    let grid: u128 = grid.iter().map(linked::count).sum();
    grid + cases as u128 + sample.unwrap_or(0) as u128
}

/// Refuses a study whose case count is above the cap.
pub fn check_count(source: &SourceMap, total: u128, max_cases: u64) -> Result<(), StudyError> {
    if total > max_cases as u128 {
        return Err(StudyError::at(
            source,
            &KeyPath::default().key("grid"),
            format!("the study expands to {total} cases, more than the limit of {max_cases}"),
        )
        .valid(format!(
            "at most {max_cases} cases, or pass --max-cases {total} to allow this many"
        )));
    }
    Ok(())
}

/// Expands the `[[grid]]` blocks.
pub fn grid(
    source: &SourceMap,
    registry: &Registry,
    blocks: &[toml::Table],
) -> Result<Vec<Vec<Assignment>>, StudyError> {
    let mut out = Vec::new();
    for (b, block) in blocks.iter().enumerate() {
        let at = KeyPath::default().key("grid").index(b);
        if block.is_empty() {
            return Err(StudyError::at(source, &at, "an empty [[grid]] block")
                .valid("at least one axis, e.g. diameter = [0.01, 0.04]"));
        }
        let (block, linked) = linked::split(block);
        let mut axes: Vec<Axis> = Vec::new();
        for (name, spec, key) in flatten(&block, &at) {
            let index = lookup(source, registry, &key, &name)?;
            let axis = axis::read(source, &key, index, registry.param(index), &spec)?;
            if axes.iter().any(|a| a.param == index) {
                return Err(StudyError::at(
                    source,
                    &key,
                    format!(
                        "`{}` is given twice in this block",
                        registry.param(index).path
                    ),
                )
                .valid("each parameter once per [[grid]] block"));
            }
            axes.push(axis);
        }
        // Odometer over the dimensions (an axis, or a group of linked axes taken element
        // by element), last fastest.
        let dims = linked::dimensions(source, registry, &at, linked.as_ref(), &axes)?;
        let mut digits = vec![0usize; dims.len()];
        loop {
            let mut assignments: Vec<Assignment> = dims
                .iter()
                .zip(&digits)
                .flat_map(|(dim, &d)| dim.iter().map(move |&a| (a, d)))
                .map(|(a, d)| {
                    let (value, origin) = axes[a].values[d].clone();
                    Assignment {
                        param: axes[a].param,
                        value,
                        origin,
                    }
                })
                .collect();
            // In the order the axes were written (labels and errors read as the block).
            assignments.sort_by_key(|x| axes.iter().position(|a| a.param == x.param));
            out.push(assignments);
            let mut k = dims.len();
            loop {
                if k == 0 {
                    break;
                }
                k -= 1;
                digits[k] += 1;
                if digits[k] < axes[dims[k][0]].values.len() {
                    break;
                }
                digits[k] = 0;
            }
            if digits.iter().all(|&d| d == 0) {
                break;
            }
        }
    }
    Ok(out)
}

/// The explicit `[[case]]` entries: one value per key.
pub fn cases(
    source: &SourceMap,
    registry: &Registry,
    entries: &[toml::Table],
) -> Result<Vec<Vec<Assignment>>, StudyError> {
    entries
        .iter()
        .enumerate()
        .map(|(c, entry)| {
            flatten(entry, &KeyPath::default().key("case").index(c))
                .into_iter()
                .map(|(name, v, key)| {
                    let param = lookup(source, registry, &key, &name)?;
                    let value = Value::from_toml(&v).ok_or_else(|| {
                        StudyError::at(source, &key, format!("{v} is not a parameter value"))
                            .valid(registry.param(param).valid_text())
                    })?;
                    Ok(Assignment {
                        param,
                        value,
                        origin: key,
                    })
                })
                .collect()
        })
        .collect()
}

/// How `[sample]` draws its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleMethod {
    LatinHypercube,
    Uniform,
}

/// A validated `[sample]`: `n` points over `{ from, to [, scale] }` ranges.
pub struct Sample {
    pub n: usize,
    pub method: SampleMethod,
    pub seed: u64,
    /// (param, from, to, log, key)
    pub ranges: Vec<(usize, f64, f64, bool, KeyPath)>,
}

pub fn read_sample(
    source: &SourceMap,
    registry: &Registry,
    raw: &super::schema::RawSample,
) -> Result<Sample, StudyError> {
    let at = KeyPath::default().key("sample");
    if !(1..=i64::from(u32::MAX)).contains(&raw.n) {
        return Err(StudyError::at(
            source,
            &at.clone().key("n"),
            format!("n = {} points", raw.n),
        )
        .valid("an integer ≥ 1"));
    }
    let method = match raw.method.as_deref() {
        None | Some("latin-hypercube") => SampleMethod::LatinHypercube,
        Some("uniform") => SampleMethod::Uniform,
        Some(other) => {
            return Err(StudyError::at(
                source,
                &at.clone().key("method"),
                format!("unknown method \"{other}\""),
            )
            .valid("\"latin-hypercube\" or \"uniform\"")
            .suggest(other, ["latin-hypercube", "uniform"]));
        }
    };
    let mut ranges = Vec::new();
    for (name, spec, key) in flatten(&raw.ranges, &at.clone().key("ranges")) {
        let name = name.as_str();
        let param = lookup(source, registry, &key, name)?;
        if !matches!(
            registry.param(param).check,
            Check::Positive | Check::NonNegative | Check::Finite | Check::Range { .. }
        ) {
            return Err(StudyError::at(source, &key, format!("`{name}` cannot be sampled"))
                .valid("a real-valued parameter (use a [[grid]] list for names, integers and switches)"));
        }
        let valid = "{ from = A, to = B } or { from = A, to = B, scale = \"log\" }";
        let table = spec.as_table().ok_or_else(|| {
            StudyError::at(source, &key, "a sample range is a table").valid(valid)
        })?;
        let Span { from, to, log } =
            read_span(source, &key, table, &["from", "to", "scale"], valid)?;
        ranges.push((param, from, to, log, key));
    }
    if ranges.is_empty() {
        return Err(
            StudyError::at(source, &at.key("ranges"), "[sample] has no ranges")
                .valid("[sample.ranges] with e.g. diameter = { from = 0.01, to = 0.04 }"),
        );
    }
    Ok(Sample {
        n: raw.n as usize,
        method,
        seed: raw.seed.unwrap_or(0) as u64,
        ranges,
    })
}

/// Draws the sample: Latin hypercube (one point per stratum along every axis) or
/// independent uniform draws, in [from, to] (or log-uniform), from the seed alone.
pub fn sample(s: &Sample) -> Vec<Vec<Assignment>> {
    let mut rng = SplitMix64::new(s.seed);
    let dims = s.ranges.len();
    let unit: Vec<Vec<f64>> = match s.method {
        SampleMethod::Uniform => (0..s.n)
            .map(|_| (0..dims).map(|_| rng.next_f64()).collect())
            .collect(),
        SampleMethod::LatinHypercube => {
            let strata: Vec<Vec<usize>> = (0..dims).map(|_| rng.permutation(s.n)).collect();
            (0..s.n)
                .map(|i| {
                    (0..dims)
                        .map(|d| (strata[d][i] as f64 + rng.next_f64()) / s.n as f64)
                        .collect()
                })
                .collect()
        }
    };
    unit.into_iter()
        .map(|point| {
            point
                .iter()
                .zip(&s.ranges)
                .map(|(&u, (param, from, to, log, key))| {
                    let x = if *log {
                        (from.ln() + u * (to.ln() - from.ln())).exp()
                    } else {
                        from + u * (to - from)
                    };
                    Assignment {
                        param: *param,
                        value: Value::Real(x),
                        origin: key.clone(),
                    }
                })
                .collect()
        })
        .collect()
}
