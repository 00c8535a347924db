//! The sweep's schedule (`sweep::schedule`): which units the workers take in which order,
//! and where a short run's batches are halved. The schedule changes only the time (every
//! case's numbers are its run alone: tests/sweep.rs); here: every case is run exactly
//! once, the list runs longest first, a batch is halved only where the cost model says
//! the whole run ends sooner, and the paper study on 2 threads gives each thread 9 cases.

mod common;

use std::path::Path;

use kedsweep::case::Asked;
use kedsweep::study::{LoadOptions, ResolvedCase, Study};
use kedsweep::sweep::cost::{batch_core_s, estimate, wall_s};
use kedsweep::sweep::schedule::{makespan, order};
use kedsweep::sweep::work::{Work, group};

use common::study;

/// The study's work for `lanes` on `threads`, its units' modelled costs, and the modelled
/// run of the grouping as it was.
fn scheduled<'a>(study: &'a Study, lanes: usize, threads: usize) -> (Vec<Work<'a>>, Vec<f64>, f64) {
    let todo: Vec<&ResolvedCase> = study.cases.iter().collect();
    let asked = Asked {
        indicators: &study.indicators,
        every: study.output.every,
        cancel: None,
        time_limit_s: None,
    };
    let tangent = study.indicators.lyapunov.enabled;
    let cost = |w: &Work| batch_core_s(w.cases(), tangent, study.output.every);
    let grouped = group(&todo, &asked, lanes);
    let unsplit = makespan(&grouped.iter().map(cost).collect::<Vec<_>>(), threads);
    let work = order(grouped, threads, cost);
    let costs: Vec<f64> = work.iter().map(cost).collect();
    // Each case once, whatever the split.
    let mut indices: Vec<usize> = work
        .iter()
        .flat_map(|w| w.cases().iter().map(|c| c.index))
        .collect();
    indices.sort_unstable();
    assert_eq!(indices, (0..study.cases.len()).collect::<Vec<_>>());
    // Longest first, and never a longer modelled run than the grouping's own.
    assert!(costs.windows(2).all(|p| p[0] >= p[1]), "{costs:?}");
    assert!(makespan(&costs, threads) <= unsplit);
    (work, costs, unsplit)
}

fn widths(work: &[Work]) -> Vec<usize> {
    work.iter().map(|w| w.cases().len()).collect()
}

#[test]
fn the_paper_study_on_two_threads_gives_each_thread_nine_cases() {
    let paper = Study::load(Path::new("studies/paper.toml"), &LoadOptions::default()).unwrap();
    assert_eq!(paper.cases.len(), 18);
    // One thread: nothing to balance, the grouping as it is (4 + 4 + 4 + 4 + 2).
    let (one, _, _) = scheduled(&paper, 4, 1);
    assert_eq!(widths(&one), [4, 4, 4, 4, 2]);
    // Two: the pair would end the run on one thread; as two cases alone each thread
    // takes 4 + 4 + 1.
    let (two, costs, unsplit) = scheduled(&paper, 4, 2);
    assert_eq!(widths(&two), [4, 4, 4, 4, 1, 1]);
    // By the model (its gains measured, docs/PERFORMANCE.md) that is ≥ 5 % sooner.
    assert!(
        makespan(&costs, 2) < 0.95 * unsplit,
        "{costs:?} against {unsplit}"
    );
    // --lanes 1: every case alone, whatever the threads.
    let (alone, _, _) = scheduled(&paper, 1, 2);
    assert_eq!(widths(&alone), [1; 18]);
}

#[test]
fn many_units_per_thread_are_not_split_and_run_longest_first() {
    // 40 diameters at 0.01 s, then the same at 0.02 s: 10 batches of the short cases,
    // then 10 of the long ones, in case-index order.
    let grid = "diameter = { from = 0.015, to = 0.035, steps = 40 }";
    let s = study(&format!(
        "[[grid]]\n{grid}\n\"simulation.duration\" = [0.01]\n\
         [[grid]]\n{grid}\n\"simulation.duration\" = [0.02]\n"
    ));
    assert_eq!(s.cases.len(), 80);
    assert_eq!(s.cases[0].params.simulation.duration, 0.01);
    let (work, costs, _) = scheduled(&s, 4, 2);
    assert_eq!(widths(&work), [4; 20]);
    assert!(costs[0] > costs[19], "the long batches first: {costs:?}");
    let longest = work[0].cases().iter().map(|c| c.params.simulation.duration);
    assert!(longest.into_iter().all(|d| d == 0.02));
}

#[test]
fn a_few_cases_on_many_threads_run_alone_when_that_ends_sooner() {
    // 3 cases on 4 threads: the batch of 2 would take longer than each case alone.
    let s = study("[[grid]]\ndiameter = [0.015, 0.02, 0.025]\n");
    let (four, _, _) = scheduled(&s, 4, 4);
    assert_eq!(widths(&four), [1, 1, 1]);
    // On one thread the pair is cheaper than its two cases in turn.
    let (one, _, _) = scheduled(&s, 4, 1);
    assert_eq!(widths(&one), [2, 1]);
}

#[test]
fn the_plans_wall_time_is_the_schedules_not_core_seconds_over_cores() {
    let paper = Study::load(Path::new("studies/paper.toml"), &LoadOptions::default()).unwrap();
    let core_s = estimate(&paper).core_hours * 3600.0;
    // On 1 core: every unit in turn, the core-seconds themselves.
    assert!((wall_s(&paper, 1) - core_s).abs() < 1e-9 * core_s);
    // On 2: the schedule's 4 + 4 + 1 per thread (the pair split costs a little more).
    let (_, costs, _) = scheduled(&paper, 4, 2);
    assert_eq!(wall_s(&paper, 2), makespan(&costs, 2));
    assert!(wall_s(&paper, 2) > core_s / 2.0);
    // 3 cases on 16 cores: at least one case's time, not a sixteenth of the three.
    let s = study("[[grid]]\ndiameter = [0.015, 0.02, 0.025]\n");
    let one = batch_core_s(&[&s.cases[0]], true, s.output.every);
    let three = estimate(&s).core_hours * 3600.0;
    assert!(wall_s(&s, 16) >= one && one > 3.0 * three / 16.0);
}
