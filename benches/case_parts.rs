//! What a case costs beyond its integration (docs/PERFORMANCE.md, issue 18): the paper
//! study's baseline case (eq21, steel, d = 20 mm, 36.64 kg, from rest, 1 s) at the paper
//! study's settings (tangent λ₁ on, series every 2 steps = 5 kHz) as a whole, its
//! integration alone (with and without the tangent vectors), and each piece of the work
//! after it on the case's own recorded series: the series indicators of x, y, z (with and
//! without Rosenstein's λ₁), Rosenstein's λ₁ of y and its nearest-neighbour search (a
//! k-d tree against the brute-force scan it replaced), the modes at t = 0, and the encoding of the
//! case's rows. One core. `cargo bench --bench case_parts`.

use std::sync::OnceLock;

use divan::Bencher;
use kedsweep::case::{self, Asked, Shared, integrate};
use kedsweep::chaos::series::{LabelExponent, SeriesOptions, analyze_series_with};
use kedsweep::solve::newmark::NoObserver;
use kedsweep::solve::tangent::{TangentSettings, Tangents};
use kedsweep::study::{LoadOptions, Study};

fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    divan::main();
}

/// The paper study's settings for the baseline case.
const STUDY: &str =
    "name = \"parts\"\n[simulation]\ninitial = \"rest\"\nduration = 1.0\n[output]\nevery = 2\n";

fn study() -> &'static Study {
    static STUDY_CELL: OnceLock<Study> = OnceLock::new();
    STUDY_CELL.get_or_init(|| {
        Study::from_text(
            std::path::Path::new("parts.toml"),
            STUDY.into(),
            &LoadOptions::default(),
        )
        .expect("a valid study")
    })
}

fn asked(study: &Study) -> Asked<'_> {
    Asked {
        indicators: &study.indicators,
        every: study.output.every,
        cancel: None,
        time_limit_s: None,
    }
}

/// The case's recorded series (t, then the 12 state columns), computed once.
fn series() -> &'static ndarray::Array2<f64> {
    static SERIES: OnceLock<ndarray::Array2<f64>> = OnceLock::new();
    SERIES.get_or_init(|| {
        let s = study();
        let r = case::run(&s.cases[0], asked(s), &mut None, &Shared::default());
        r.record.series()
    })
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn whole_case(bencher: Bencher) {
    let s = study();
    let shared = Shared::default();
    let mut ws = None;
    bencher.bench_local(|| case::run(&s.cases[0], asked(s), &mut ws, &shared));
}

/// The integration alone: plain, with the tangent vector, and with the tangent vector and
/// the case's recorder (series every 2 steps, limb forces and stresses every step).
#[divan::bench(args = ["plain", "tangent", "tangent + recorder"], sample_count = 5, sample_size = 1)]
fn integration(bencher: Bencher, variant: &str) {
    let c = &study().cases[0];
    let shared = integrate::Shared::default();
    let mut ws = None;
    bencher.bench_local(|| {
        let mut tangents = (variant != "plain").then(|| {
            let settings = TangentSettings {
                renorm_steps: 10,
                transient: 0.5,
                seed: 1,
            };
            Tangents::new(180, 1, settings)
        });
        let riders = integrate::Riders {
            tangents: tangents.as_mut(),
            twin: None,
        };
        if variant == "tangent + recorder" {
            let mut recorder = kedsweep::case::record::Recorder::new(2);
            integrate::integrate_with(c, None, &mut ws, &shared, &mut recorder, riders)
        } else {
            integrate::integrate_with(c, None, &mut ws, &shared, &mut NoObserver, riders)
        }
    });
}

#[divan::bench(args = ["with rosenstein", "without rosenstein"], sample_count = 5, sample_size = 1)]
fn series_indicators_xyz(bencher: Bencher, variant: &str) {
    let series = series();
    let options = SeriesOptions {
        seed: 1,
        c_count: 100,
        exponent: LabelExponent::Series,
        rosenstein: variant == "with rosenstein",
    };
    bencher.bench_local(|| {
        [(1, 7), (2, 8), (3, 9)].map(|(x, v)| {
            analyze_series_with(
                series.column(0),
                series.column(x),
                Some(series.column(v)),
                &options,
            )
            .ok()
        })
    });
}

/// y after the indicators' first tenth, as Rosenstein embeds it: (samples, dt, delay,
/// Theiler window = one mean period).
fn y_embedding() -> (Vec<f64>, f64, usize, usize) {
    let series = series();
    let n = series.nrows();
    let dt = (series[[n - 1, 0]] - series[[0, 0]]) / (n - 1) as f64;
    let y = series.column(2).slice(ndarray::s![n / 10..]).to_owned();
    let r = kedsweep::chaos::rosenstein::rosenstein(y.view(), dt, 5).expect("y has λ₁");
    let f = kedsweep::chaos::spectrum::mean_frequency(y.view(), dt).expect("y oscillates");
    let period = ((1.0 / f) / dt).round() as usize;
    (y.to_vec(), dt, r.delay, period)
}

/// Rosenstein's λ₁ of y as the case computes it.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn rosenstein_y(bencher: Bencher) {
    let (y, dt, _, _) = y_embedding();
    let y = ndarray::Array1::from(y);
    bencher.bench_local(|| kedsweep::chaos::rosenstein::rosenstein(y.view(), dt, 5));
}

/// Every point's nearest neighbour in y's embedding (dimension 5, the estimate's delay and
/// Theiler window): the k-d tree against the brute-force scan it replaced.
#[divan::bench(args = ["k-d tree", "brute force"], sample_count = 5, sample_size = 1)]
fn nearest_neighbours_y(bencher: Bencher, variant: &str) {
    let (y, _, delay, theiler) = y_embedding();
    let dimension = 5;
    let n = y.len() - (dimension - 1) * delay;
    let points: Vec<usize> = (0..n).collect();
    let coordinate = |t: usize, k: usize| y[t + k * delay];
    let distance2 = |a: usize, b: usize| {
        (0..dimension)
            .map(|k| (coordinate(a, k) - coordinate(b, k)).powi(2))
            .sum::<f64>()
    };
    bencher.bench_local(|| match variant {
        "k-d tree" => kedsweep::chaos::neighbours::nearest(&points, dimension, coordinate, theiler),
        _ => points
            .iter()
            .map(|&a| {
                let mut best = (usize::MAX, f64::INFINITY);
                for &b in &points {
                    if a.abs_diff(b) > theiler {
                        let d = distance2(a, b);
                        if d > 0.0 && d < best.1 {
                            best = (b, d);
                        }
                    }
                }
                (best.0 != usize::MAX).then_some(best.0)
            })
            .collect(),
    });
}

/// What a case computes at t = 0: every natural frequency, from the eigenvalues alone.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn modes_at_t0(bencher: Bencher) {
    let setup = integrate::MechanismSetup::of(&study().cases[0]).expect("the mechanism");
    bencher.bench_local(|| {
        let frozen = setup.model.freeze(&setup.model.pose(0.0));
        kedsweep::fem::modal::frequencies(&setup.model, &frozen, None)
    });
}

/// The `modes` command's six lowest modes with their shapes and energy splits (what a
/// case computed at t = 0 before 2026-12-24).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn mode_shapes_at_t0(bencher: Bencher) {
    let setup = integrate::MechanismSetup::of(&study().cases[0]).expect("the mechanism");
    bencher.bench_local(|| {
        let frozen = setup.model.freeze(&setup.model.pose(0.0));
        kedsweep::fem::modal::modes(&setup.model, &frozen, None, 6)
    });
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn encode_rows(bencher: Bencher) {
    use kedsweep::output::{parquet, provenance::Provenance, shard::Shard, tables};
    let s = study();
    let result = case::run(&s.cases[0], asked(s), &mut None, &Shared::default());
    let rows = [(&s.cases[0], &result)];
    let provenance = Provenance::of_this_process(1, Shard::ALL);
    let dir = tempfile::tempdir().expect("a temporary directory");
    let meta = |t: &str| tables::metadata(t, "hash", "parts", &provenance);
    bencher.bench_local(|| {
        let batches = [
            ("series", tables::series_batch(&rows, meta("series"))),
            ("limbs", tables::limbs_batch(&rows, meta("limbs"))),
            ("sections", tables::sections_batch(&rows, meta("sections"))),
            ("lyapunov", tables::lyapunov_batch(&rows, meta("lyapunov"))),
            ("cases", tables::cases_batch(&[], &rows, meta("cases"))),
        ];
        for (name, batch) in batches {
            let groups = parquet::Groups::of_table(name);
            parquet::write_part(
                &batch,
                dir.path(),
                dir.path(),
                &format!("{name}.parquet"),
                groups,
            )
            .expect("written");
        }
    });
}
