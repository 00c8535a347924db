//! The order in which the workers take the sweep's work, and the split of a short run's
//! batches. Workers take units from one list, each the next one left (greedy list
//! scheduling); the list runs longest first by the cost model of [`super::cost`] (LPT:
//! no long unit starts last). When there are few units for the threads, the end of the
//! run is one thread finishing alone: a batch is then halved (a pair becomes two cases
//! alone) wherever that finishes the whole run sooner by the model — the paper study's
//! 4 + 4 + 4 + 4 + 2 cases on 2 threads become 4 + 4 + 4 + 4 + 1 + 1, each thread 9
//! cases. The schedule changes only the time: every case's numbers are its run alone.

use super::work::Work;

/// Halving is tried only up to this many units per thread: beyond it, LPT's end is
/// within a small fraction of the run (at most one unit of many).
const SPLIT_UNITS_PER_THREAD: usize = 4;
/// A split is kept only if it shortens the modelled run by more than this fraction.
const SPLIT_GAIN: f64 = 0.01;

/// `work` in the order the workers take it, batches halved where that ends the run
/// sooner on `threads` workers; `cost` is a unit's estimated core-seconds.
pub fn order<'a>(
    mut work: Vec<Work<'a>>,
    threads: usize,
    cost: impl Fn(&Work<'a>) -> f64,
) -> Vec<Work<'a>> {
    let threads = threads.max(1);
    if work.len() <= SPLIT_UNITS_PER_THREAD * threads {
        loop {
            let now = makespan(&costs(&work, &cost), threads);
            let best = (0..work.len())
                .filter(|&i| work[i].in_lockstep() >= 2)
                .map(|i| {
                    let mut tried = work.clone();
                    let halves = halve(tried.remove(i));
                    tried.splice(i..i, halves);
                    (makespan(&costs(&tried, &cost), threads), tried)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            match best {
                Some((span, tried)) if span < now * (1.0 - SPLIT_GAIN) => work = tried,
                _ => break,
            }
        }
    }
    let costs = costs(&work, &cost);
    let mut ranked: Vec<(f64, Work<'a>)> = costs.into_iter().zip(work).collect();
    // Stable: equal costs keep their case-index order.
    ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
    ranked.into_iter().map(|(_, w)| w).collect()
}

fn costs<'a>(work: &[Work<'a>], cost: &impl Fn(&Work<'a>) -> f64) -> Vec<f64> {
    work.iter().map(cost).collect()
}

/// A batch as two of half its width (a pair: two cases alone).
fn halve(work: Work<'_>) -> Vec<Work<'_>> {
    match work {
        Work::Batch(cases) if cases.len() == 2 => cases.into_iter().map(Work::One).collect(),
        Work::Batch(mut cases) => {
            let second = cases.split_off(cases.len() / 2);
            vec![Work::Batch(cases), Work::Batch(second)]
        }
        one => vec![one],
    }
}

/// The end time of greedy list scheduling of `costs`, longest first, on `threads`
/// workers: each unit goes to the worker that is free first.
pub fn makespan(costs: &[f64], threads: usize) -> f64 {
    let mut sorted = costs.to_vec();
    sorted.sort_by(|a, b| b.total_cmp(a));
    let mut free = vec![0.0_f64; threads.max(1)];
    for c in sorted {
        let first = (0..free.len())
            .min_by(|&a, &b| free[a].total_cmp(&free[b]))
            .expect("a worker");
        free[first] += c;
    }
    free.into_iter().fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::makespan;

    #[test]
    fn makespan_is_lpt_on_the_freest_worker() {
        // 3, 3, 2, 2, 2 on 2 workers: 3 | 3, then 2 | 2, then 2 on one: 7.
        assert_eq!(makespan(&[2.0, 3.0, 2.0, 3.0, 2.0], 2), 7.0);
        assert_eq!(makespan(&[2.0, 3.0, 2.0, 3.0, 2.0], 1), 12.0);
        assert_eq!(makespan(&[2.0, 3.0], 4), 3.0);
        assert_eq!(makespan(&[], 2), 0.0);
    }
}
