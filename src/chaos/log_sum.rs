//! Sums of logarithms without a logarithm per term, for Rosenstein's divergence curve:
//! Σ ln d at each separation over thousands of pairs (4 M terms on a 5,000-sample
//! series, where one `ln` each had been 11 of the curve's 28 ms).
//!
//! Each sum is kept as its product's exponent and mantissa: the exponents (integers) add
//! exactly, the mantissas (each in [1, 2)) multiply, and every [`FACTORS`] factors the
//! product's own exponent moves into the integer sum, so one `ln` serves a whole column.
//! Round-off: ≈ FACTORS·ε relative in the product between renormalisations, i.e.
//! ≈ 1e−13 absolute in a sum of thousands of logarithms of magnitude ~20 — the size of a
//! running sum's own rounding.
//!
//! The sums are held as columns (mantissas, exponents, counts), so that one pair's
//! distances at every separation go in as vector operations when all of them are normal
//! numbers (the common case), and term by term otherwise — the same operations in the
//! same order either way, so the same bits.

/// Factors between renormalisations: a mantissa stays below 2^FACTORS.
pub const FACTORS: usize = 512;
const MANTISSA_BITS: u64 = (1 << 52) - 1;
const ONE: u64 = 0x3ff << 52;

/// Σ ln d of the positive terms added, one sum per column.
#[derive(Debug, Clone)]
pub struct LogSums {
    mantissa: Vec<f64>,
    exponent: Vec<i64>,
    count: Vec<u64>,
}

/// `d`'s exponent and mantissa in [1, 2) (d > 0 and finite).
fn split(d: f64) -> (i64, f64) {
    if d < f64::MIN_POSITIVE {
        // Subnormal: scale it into the normal range first (exactly).
        let (e, m) = split(d * 2f64.powi(64));
        return (e - 64, m);
    }
    let bits = d.to_bits();
    (
        (bits >> 52) as i64 - 1023,
        f64::from_bits(bits & MANTISSA_BITS | ONE),
    )
}

impl LogSums {
    /// `columns` empty sums.
    pub fn new(columns: usize) -> Self {
        LogSums {
            mantissa: vec![1.0; columns],
            exponent: vec![0; columns],
            count: vec![0; columns],
        }
    }

    /// Adds ln d_i to column i for every positive d_i of `d` (columns beyond `d` keep
    /// theirs); an infinite d makes its column's sum infinite, as ln would.
    pub fn add_positive(&mut self, d: &[f64]) {
        let n = d.len();
        let (mantissa, exponent, count) = (
            &mut self.mantissa[..n],
            &mut self.exponent[..n],
            &mut self.count[..n],
        );
        if d.iter()
            .all(|&v| (f64::MIN_POSITIVE..=f64::MAX).contains(&v))
        {
            // All normal: `split` without its branch, lane-parallel.
            for i in 0..n {
                let bits = d[i].to_bits();
                count[i] += 1;
                exponent[i] += (bits >> 52) as i64 - 1023;
                mantissa[i] *= f64::from_bits(bits & MANTISSA_BITS | ONE);
            }
            return;
        }
        for i in 0..n {
            if d[i] > 0.0 {
                count[i] += 1;
                if d[i].is_finite() {
                    let (e, m) = split(d[i]);
                    exponent[i] += e;
                    mantissa[i] *= m;
                } else {
                    mantissa[i] = f64::INFINITY;
                }
            }
        }
    }

    /// Moves each mantissa's exponent into its integer sum; due at least every
    /// [`FACTORS`] additions.
    pub fn renormalise(&mut self) {
        for (m, e) in self.mantissa.iter_mut().zip(&mut self.exponent) {
            if m.is_finite() {
                let (de, dm) = split(*m);
                *e += de;
                *m = dm;
            }
        }
    }

    /// The mean of each column's logarithms; NaN where none was added.
    pub fn means(&self) -> impl Iterator<Item = f64> + '_ {
        (0..self.count.len()).map(|i| {
            if self.count[i] == 0 {
                return f64::NAN;
            }
            (self.mantissa[i].ln() + self.exponent[i] as f64 * std::f64::consts::LN_2)
                / self.count[i] as f64
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_sums_are_the_sums_of_logarithms_to_round_off() {
        // 20,000 rows of four columns over 600 decades (subnormals included; column 3
        // only normal numbers, so that rows without a subnormal take the vector path),
        // mean ≈ −25. Both sums carry round-off of ≈ √n·ε ≈ 1e−14 relative (n·ε ≈ 4e−12
        // at worst); seen: 2e−15. A lost factor, exponent or renormalisation would be off
        // by ≥ 1e−5.
        let mut rng = crate::rng::SplitMix64::new(5);
        let mut logs = LogSums::new(4);
        let mut direct = [0.0; 4];
        for i in 0..20_000 {
            // At least every FACTORS rows, as the curve's loop does; more often at random.
            if i % FACTORS == 0 || rng.next_f64() < 1.0 / 300.0 {
                logs.renormalise();
            }
            let row: [f64; 4] = std::array::from_fn(|c| {
                let decades = if c == 3 { 300.0 } else { 600.0 };
                10f64
                    .powf(-(decades / 2.0 + 10.0) + decades * rng.next_f64())
                    .max(f64::from_bits(1))
            });
            logs.add_positive(&row);
            for c in 0..4 {
                direct[c] += row[c].ln();
            }
        }
        for (mean, direct) in logs.means().zip(direct) {
            let direct = direct / 20_000.0;
            assert!(
                (mean - direct).abs() <= 1e-12 * direct.abs(),
                "{mean} vs {direct}"
            );
        }
    }

    #[test]
    fn zeros_negatives_and_infinities_are_as_ln_would_have_them() {
        let mut logs = LogSums::new(5);
        assert!(logs.means().all(f64::is_nan));
        // 0, −1 and NaN are not positive: skipped. ∞: the sum is infinite.
        logs.add_positive(&[0.0, -1.0, f64::NAN, f64::INFINITY]);
        logs.add_positive(&[2.0, 2.0, 2.0, 2.0, 4.0]);
        let means: Vec<f64> = logs.means().collect();
        // ln 2 and ln 4 to their last bits (one addition of exactly scaled ln 2).
        for mean in &means[..3] {
            assert!((mean - 2f64.ln()).abs() <= 1e-15, "{mean}");
        }
        assert_eq!(means[3], f64::INFINITY);
        assert!((means[4] - 4f64.ln()).abs() <= 1e-15, "{}", means[4]);
    }

    #[test]
    fn the_vector_path_gives_the_bits_of_the_term_by_term_path() {
        // The same normal rows, once alone (vector path) and once beside a subnormal in an
        // extra column (term by term): the shared columns' sums must be bit for bit equal.
        let mut rng = crate::rng::SplitMix64::new(9);
        let (mut fast, mut slow) = (LogSums::new(3), LogSums::new(4));
        for i in 0..3000 {
            if i % FACTORS == 0 {
                fast.renormalise();
                slow.renormalise();
            }
            let row: [f64; 3] = std::array::from_fn(|_| 10f64.powf(-30.0 + 40.0 * rng.next_f64()));
            fast.add_positive(&row);
            slow.add_positive(&[row[0], row[1], row[2], 1e-310]);
        }
        let (fast, slow): (Vec<f64>, Vec<f64>) = (fast.means().collect(), slow.means().collect());
        for c in 0..3 {
            assert_eq!(fast[c].to_bits(), slow[c].to_bits(), "column {c}");
        }
    }
}
