//! `REPRODUCTION.md`: for each of the paper's figures, its words next to our indicators
//! for the same two cases — from rest, from a quasi-static start, and over a longer
//! window — the figure, and a verdict per claim with the reason.

use std::fmt::Write;

use super::paper::{FIGURES, Figure};
use super::source::number;
pub use super::source::{LONG, REST, STATIC, Source};
use super::verdict::{Judgement, Verdict, claim_words, judge_claim};
use crate::output::run::{AXES, Run};
use crate::output::schema::{self, cases};

fn provenance(s: &Source) -> String {
    let m = &s.run.manifest;
    let duration = s
        .run
        .cases
        .numbers(&schema::parameter("simulation.duration"))
        .map(|d| {
            let (lo, hi) = d
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
            if lo == hi {
                format!("{lo} s")
            } else {
                format!("{lo}–{hi} s")
            }
        })
        .unwrap_or_default();
    format!(
        "- {}: `{}` — study `{}` (hash {}, {} cases, duration {duration}), kedsweep {} at git {}",
        s.name,
        s.run.root.display(),
        m.study_name,
        m.study_hash,
        m.case_count,
        m.kedsweep_version,
        m.git_revision.as_deref().unwrap_or("unknown"),
    )
}

fn indicator_table(figure: &Figure, sources: &[Source], index: usize) -> String {
    let mut columns: Vec<(String, &Run, usize)> = Vec::new();
    for s in sources {
        if let Some(pair) = &s.pairs[index] {
            for (v, &row) in pair.rows.iter().enumerate() {
                columns.push((
                    format!("{} ({})", figure.variants[v].legend, s.name),
                    s.run,
                    row,
                ));
            }
        }
    }
    let mut out = String::new();
    let head: Vec<&str> = columns.iter().map(|c| c.0.as_str()).collect();
    let _ = writeln!(out, "| | {} |", head.join(" | "));
    let _ = writeln!(out, "|---|{}", "---|".repeat(columns.len()));
    let row = |out: &mut String, name: &str, f: &dyn Fn(&Run, usize) -> String| {
        let cells: Vec<String> = columns.iter().map(|(_, run, r)| f(run, *r)).collect();
        let _ = writeln!(out, "| {name} | {} |", cells.join(" | "));
    };
    row(&mut out, "window [s]", &|run, r| {
        number(run.number(&schema::parameter("simulation.duration"), r), 2)
    });
    row(&mut out, "λ₁ tangent ± 95 % [1/s]", &|run, r| {
        let converged = run.cases.bools(cases::LLE_CONVERGED).and_then(|v| v[r]);
        let status = run.text(cases::LLE_STATUS, r);
        let mark = match (converged == Some(true), status.is_empty()) {
            (true, _) => String::new(),
            (false, true) => " (not converged)".into(),
            (false, false) => format!(" ({status})"),
        };
        let ci = run.number(cases::LLE_CI95_PER_S, r);
        let error = if ci.is_finite() {
            format!(" ± {}", number(ci, 3))
        } else {
            String::new()
        };
        format!(
            "{}{error}{mark}",
            number(run.number(cases::LLE_PER_S, r), 3)
        )
    });
    row(&mut out, "λ₁ window after transient [s]", &|run, r| {
        format!(
            "{} after {}",
            number(run.number(cases::LLE_WINDOW_S, r), 2),
            number(run.number(cases::LLE_TRANSIENT_S, r), 2)
        )
    });
    row(&mut out, "λ₁ Rosenstein [1/s]", &|run, r| {
        number(run.number(cases::LLE_SERIES_PER_S, r), 3)
    });
    for (_, _, a) in AXES {
        row(&mut out, &format!("label {a}"), &|run, r| {
            let l = run.text(&cases::label(a), r);
            if l.is_empty() { "–".into() } else { l.into() }
        });
    }
    for (_, _, a) in AXES {
        row(&mut out, &format!("0–1 K {a}"), &|run, r| {
            number(run.number(&cases::k01(a), r), 2)
        });
    }
    for (_, _, a) in AXES {
        row(&mut out, &format!("f dominant {a} [Hz]"), &|run, r| {
            number(run.number(&cases::dominant_freq(a), r), 2)
        });
    }
    for (_, _, a) in AXES {
        row(&mut out, &format!("RMS {a} [µm]"), &|run, r| {
            number(1e6 * run.number(&cases::rms(a), r), 1)
        });
    }
    row(&mut out, "f1 at t = 0 [Hz]", &|run, r| {
        number(run.number(&cases::frequency(1), r), 3)
    });
    row(&mut out, "max joint displacement ratio", &|run, r| {
        number(run.number(cases::MAX_JOINT_DISPLACEMENT_RATIO, r), 4)
    });
    row(&mut out, "max platform rotation [rad]", &|run, r| {
        number(run.number(cases::MAX_ROTATION_RAD, r), 4)
    });
    row(&mut out, "within the model's validity", &|run, r| match run
        .cases
        .bools(cases::VALID)
        .and_then(|v| v[r])
    {
        Some(true) => "yes".into(),
        Some(false) => "**no**".into(),
        None => "–".into(),
    });
    out
}

fn cell(j: &Option<Judgement>) -> String {
    match j {
        None => "(not run)".into(),
        Some(j) => format!("**{}** — {}", j.verdict.word(), j.reason),
    }
}

/// The whole report as Markdown. `command` is the invocation that regenerates it.
pub fn render(command: &str, sources: &[Source]) -> String {
    let mut out = String::new();
    let mut summary = String::new();
    let mut counts = vec![[0usize; 3]; sources.len()];
    let mut changed: Vec<String> = Vec::new();
    let mut body = String::new();
    for (index, figure) in FIGURES.iter().enumerate() {
        let _ = writeln!(
            body,
            "## Fig. {} — {}, {}: {} vs {}\n",
            figure.number,
            figure.trajectory,
            figure.compares,
            figure.variants[0].legend,
            figure.variants[1].legend
        );
        let _ = writeln!(
            body,
            "The paper: “From Fig. {}, {}”\n",
            figure.number, figure.words
        );
        let _ = writeln!(body, "{}", indicator_table(figure, sources, index));
        let _ = writeln!(
            body,
            "| claim | {} |",
            sources
                .iter()
                .map(|s| s.name)
                .collect::<Vec<_>>()
                .join(" | ")
        );
        let _ = writeln!(body, "|---|{}", "---|".repeat(sources.len()));
        for claim in figure.claims {
            let judgements: Vec<Option<Judgement>> = sources
                .iter()
                .map(|s| {
                    s.pairs[index]
                        .as_ref()
                        .map(|p| judge_claim(figure, claim, p))
                })
                .collect();
            let words = claim_words(figure, claim);
            let cells: Vec<String> = judgements.iter().map(cell).collect();
            let _ = writeln!(body, "| {words} | {} |", cells.join(" | "));
            let verdicts: Vec<String> = judgements
                .iter()
                .map(|j| {
                    j.as_ref()
                        .map_or("–".into(), |j| j.verdict.word().to_string())
                })
                .collect();
            let _ = writeln!(
                summary,
                "| {} | {words} | {} |",
                figure.number,
                verdicts.join(" | ")
            );
            for (c, j) in counts.iter_mut().zip(&judgements) {
                if let Some(j) = j {
                    c[j.verdict as usize] += 1;
                }
            }
            let static_start = sources.iter().position(|s| s.name == STATIC);
            if let (Some(Some(a)), Some(Some(b))) = (
                judgements.first(),
                static_start.and_then(|k| judgements.get(k)),
            ) && a.verdict != b.verdict
            {
                changed.push(format!(
                    "Fig. {} “{words}”: {} from rest, {} from the quasi-static start",
                    figure.number,
                    a.verdict.word(),
                    b.verdict.word()
                ));
            }
        }
        let _ = writeln!(body);
        for s in sources {
            if let (Some(dir), Some(_)) = (&s.figures, &s.pairs[index]) {
                let _ = writeln!(
                    body,
                    "![Fig. {} ({})]({dir}/{})\n",
                    figure.number,
                    s.name,
                    figure.file_name()
                );
            }
        }
    }

    let _ = writeln!(out, "# Reproduction of the paper's Figs. 3–11\n");
    let _ = writeln!(
        out,
        "Generated by `{command}` — do not edit by hand; re-run it after a change to the model or the code.\n"
    );
    let _ = writeln!(out, "Runs:\n");
    for s in sources {
        let _ = writeln!(out, "{}", provenance(s));
    }
    let _ = writeln!(out, "\n{RULES}");
    let _ = writeln!(out, "## Findings\n");
    out.push_str(&super::findings::findings(sources));
    let _ = writeln!(out, "## Summary\n");
    let _ = writeln!(
        out,
        "| Fig. | claim | {} |",
        sources
            .iter()
            .map(|s| s.name)
            .collect::<Vec<_>>()
            .join(" | ")
    );
    let _ = writeln!(out, "|---|---|{}", "---|".repeat(sources.len()));
    out.push_str(&summary);
    let _ = writeln!(out);
    for (s, c) in sources.iter().zip(&counts) {
        let _ = writeln!(
            out,
            "- {}: {} agree, {} disagree, {} not decidable",
            s.name,
            c[Verdict::Agrees as usize],
            c[Verdict::Disagrees as usize],
            c[Verdict::NotDecidable as usize]
        );
    }
    if sources.iter().any(|s| s.name == STATIC) {
        if changed.is_empty() {
            let _ = writeln!(
                out,
                "- No verdict changes between the start from rest and the quasi-static start."
            );
        } else {
            let _ = writeln!(out, "- Verdicts that change with the quasi-static start:");
            for c in &changed {
                let _ = writeln!(out, "  - {c}");
            }
        }
    }
    let _ = writeln!(out);
    out.push_str(&body);
    out
}

const RULES: &str = "## How to read it

Each figure compares two cases of one trajectory. The tables give, per case and run, the
indicators of `docs/INDICATORS.md`: the tangent-method λ₁ of the whole mechanism state
(with its 95 % interval from batch means, its window and transient, and its status by the
convergence rule: `converged` needs a window ≥ max(10/|λ₁|, 100 renormalisations) and a
settled running estimate; `window_short` is a finite-time rate), Rosenstein's λ₁ from the
platform series, and per coordinate the label, the 0–1 test's K, the dominant frequency and
the RMS of the elastic displacement. The model is fixed by MODEL.md: nothing here was tuned
to agree with the paper.

Verdicts (`src/reproduction/verdict.rs`):
- **chaotic**: agrees if the label is `chaotic`; disagrees if a converged λ₁ < 0, if the
  label is periodic, quasi-periodic, regular or decaying (each rests on positive evidence of
  regular motion: docs/INDICATORS.md's decision table), or if K < 0.5; otherwise not
  decidable. A finite-time rate (`window_short`, `drifting`) refutes nothing.
- **periodic / quasi-periodic**: agrees if the label says so; **regular** (the paper's word for
  some cases) agrees with periodic, quasi-periodic, regular or decaying; any other label
  disagrees.
- No label (no row of the decision table holds; the reason is the case's
  `indicator_notes`) or `unstable` (the amplitude still grows: a start-up transient): not
  decidable.
- A case outside the model's validity (`valid = false`: joint displacement or platform
  rotation beyond MODEL.md's limits, or a limb above its yield strength — the model is
  elastic; the reason is the case's `invalid_reason`): every claim about it is not
  decidable.
- **effect of a parameter**: the relative RMS distance of the two cases' displacement series
  (largest over x, y, z). Our reading of the paper's words: \"a certain effect\" ≥ 5 %, \"an
  obvious effect\" ≥ 20 %, \"a very obvious effect\" ≥ 50 %.
- A claim about both cases takes the worse of the two verdicts.

The paper's text for Figs. 6 and 7 names Eq. (21), but both figures are in its numerical
example 2, whose motion is Eq. (22); we read them as Eq. (22). A 1 s window (the paper's)
holds only a few periods of the lowest modes (their frequencies: Findings), so an exponent
of order 1 1/s is not converged in it:
the \"longer run\" column repeats the cases as far as the limb stroke allows
(`studies/paper-long.toml`; its durations: Runs above).
";
