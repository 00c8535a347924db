//! What the sweep keeps of one case while it runs: the platform series every
//! `output.every` steps (as an ndarray at the boundary), the extremes and RMS of the
//! platform displacement, the validity measures of MODEL.md §4 and each limb's force and
//! stress extremes with their times. Memory is one case's series.

use ndarray::Array2;

use crate::duffing::DuffingSystem;
use crate::fem::system::MechanismSystem;
use crate::mechanism::geometry::LIMBS;
use crate::solve::newmark::{Observer, State};
use crate::vec3::{self, cross};

/// Series columns: t, then x, y, z, rx, ry, rz, vx, vy, vz, wx, wy, wz (named in
/// `output::schema::series`).
pub const SERIES_COLUMNS: usize = 13;
/// Where a coordinate's velocity sits after its displacement.
pub const VELOCITY_OFFSET: usize = 6;

/// The (displacement, velocity) columns of platform coordinate `i` (0: x, 1: y, 2: z; the
/// Duffing model's x is 0).
pub fn recorded_columns(i: usize) -> (usize, usize) {
    (1 + i, 1 + i + VELOCITY_OFFSET)
}

/// One limb's force extremes over the run.
#[derive(Debug, Clone, PartialEq)]
pub struct LimbExtremes {
    /// Largest axial tension, N (0 if never in tension) and when.
    pub max_tension_n: f64,
    pub max_tension_time_s: f64,
    /// Largest axial compression as a positive force, N, and when.
    pub max_compression_n: f64,
    pub max_compression_time_s: f64,
    /// Smallest P_cr/(−N) while in compression (+∞ if never compressed), and when.
    pub min_buckling_margin: f64,
    pub min_buckling_margin_time_s: f64,
    /// Largest normal stress |N|/A + E c |κ| over the limb's elements, Pa, and when.
    pub max_stress_pa: f64,
    pub max_stress_time_s: f64,
    /// Largest torsional shear T c/J, Pa, and when.
    pub max_shear_stress_pa: f64,
    pub max_shear_stress_time_s: f64,
    /// Largest von Mises stress √(σ² + 3τ²), Pa, and when; σ_y over it is the smallest
    /// yield margin.
    pub max_equivalent_stress_pa: f64,
    pub max_equivalent_stress_time_s: f64,
    /// The first time σ_eq exceeded σ_y, s.
    pub first_yield_time_s: Option<f64>,
}

impl LimbExtremes {
    /// σ_y / max σ_eq (+∞ unstressed).
    pub fn min_yield_margin(&self, yield_strength: f64) -> f64 {
        yield_strength / self.max_equivalent_stress_pa
    }
}

impl Default for LimbExtremes {
    fn default() -> Self {
        LimbExtremes {
            max_tension_n: 0.0,
            max_tension_time_s: 0.0,
            max_compression_n: 0.0,
            max_compression_time_s: 0.0,
            min_buckling_margin: f64::INFINITY,
            min_buckling_margin_time_s: 0.0,
            max_stress_pa: 0.0,
            max_stress_time_s: 0.0,
            max_shear_stress_pa: 0.0,
            max_shear_stress_time_s: 0.0,
            max_equivalent_stress_pa: 0.0,
            max_equivalent_stress_time_s: 0.0,
            first_yield_time_s: None,
        }
    }
}

/// The observer of one case.
#[derive(Debug, Clone)]
pub struct Recorder {
    every: u64,
    rows: Vec<f64>,
    /// Largest |x|, |y|, |z| of the platform displacement, m.
    pub max_abs: [f64; 3],
    sum_squares: [f64; 3],
    samples: u64,
    /// Largest platform-joint displacement relative to the shortest limb.
    pub max_joint_displacement_ratio: f64,
    /// Largest platform rotation |θ_0|, rad.
    pub max_rotation_rad: f64,
    pub limbs: Vec<LimbExtremes>,
    /// The last time reached, s.
    pub end_time_s: f64,
    /// Ask the integrator to stop at the first yield (`simulation.stop_on_yield`).
    stop_on_yield: bool,
    /// Ask the integrator to stop once this flag is non-zero (the sweep's clean stop).
    cancel: Option<&'static std::sync::atomic::AtomicI32>,
    /// Ask the integrator to stop at this instant (`simulation.max_wall_time`).
    deadline: Option<std::time::Instant>,
    /// Whether it stopped there.
    timed_out: std::cell::Cell<bool>,
}

impl Recorder {
    pub fn new(every: usize) -> Self {
        Recorder {
            every: every.max(1) as u64,
            rows: Vec::new(),
            max_abs: [0.0; 3],
            sum_squares: [0.0; 3],
            samples: 0,
            max_joint_displacement_ratio: 0.0,
            max_rotation_rad: 0.0,
            limbs: Vec::new(),
            end_time_s: 0.0,
            stop_on_yield: false,
            cancel: None,
            deadline: None,
            timed_out: std::cell::Cell::new(false),
        }
    }

    /// The same, ending the integration at the next step once `cancel` is non-zero.
    pub fn cancelled_by(mut self, cancel: Option<&'static std::sync::atomic::AtomicI32>) -> Self {
        self.cancel = cancel;
        self
    }

    fn cancelled(&self) -> bool {
        self.cancel
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed) != 0)
            || self.past_deadline()
    }

    /// The same, ending the integration at the first step after `deadline`.
    pub fn limited_to(mut self, deadline: Option<std::time::Instant>) -> Self {
        self.deadline = deadline;
        self
    }

    fn past_deadline(&self) -> bool {
        let past = self
            .deadline
            .is_some_and(|d| std::time::Instant::now() >= d);
        if past {
            self.timed_out.set(true);
        }
        past
    }

    /// Whether the integration ended at the wall-clock limit.
    pub fn timed_out(&self) -> bool {
        self.timed_out.get()
    }

    /// The same, ending the integration at the first limb yield when `stop`.
    pub fn stopping_on_yield(mut self, stop: bool) -> Self {
        self.stop_on_yield = stop;
        self
    }

    /// (limb 1–5, time) of the first yield, if any limb yielded.
    pub fn first_yield(&self) -> Option<(usize, f64)> {
        self.limbs
            .iter()
            .enumerate()
            .filter_map(|(i, l)| Some((i + 1, l.first_yield_time_s?)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// Whether the integration stopped at a yield (before the duration).
    pub fn stopped_on_yield(&self) -> bool {
        self.stop_on_yield && self.first_yield().is_some()
    }

    /// The series so far, one row per sample.
    pub fn series(&self) -> Array2<f64> {
        let rows = self.rows.len() / SERIES_COLUMNS;
        Array2::from_shape_vec((rows, SERIES_COLUMNS), self.rows.clone())
            .expect("rows of SERIES_COLUMNS")
    }

    /// Whether any state was recorded (the initial one counts).
    pub fn recorded(&self) -> bool {
        self.samples > 0
    }

    /// RMS of x, y, z over every step, m.
    pub fn rms(&self) -> [f64; 3] {
        let n = self.samples.max(1) as f64;
        self.sum_squares.map(|s| (s / n).sqrt())
    }

    fn platform(
        &mut self,
        step: u64,
        t: f64,
        u: [f64; 3],
        theta: [f64; 3],
        v: [f64; 3],
        w: [f64; 3],
    ) {
        self.end_time_s = t;
        for (k, &x) in u.iter().enumerate() {
            self.max_abs[k] = self.max_abs[k].max(x.abs());
            self.sum_squares[k] += x * x;
        }
        self.samples += 1;
        self.max_rotation_rad = self.max_rotation_rad.max(vec3::norm(theta));
        if step % self.every == 0 {
            self.rows.push(t);
            for block in [u, theta, v, w] {
                self.rows.extend_from_slice(&block);
            }
        }
    }
}

fn platform_state(s: &State) -> ([f64; 3], [f64; 3], [f64; 3], [f64; 3]) {
    let n = s.q.len();
    let three = |v: &[f64], at: usize| [v[at], v[at + 1], v[at + 2]];
    (
        three(&s.q, n - 6),
        three(&s.q, n - 3),
        three(&s.v, n - 6),
        three(&s.v, n - 3),
    )
}

impl Recorder {
    fn mechanism(&mut self, step: u64, t: f64, s: &State, system: &MechanismSystem) {
        let (u, theta, v, w) = platform_state(s);
        self.platform(step, t, u, theta, v, w);
        let frozen = &system.frozen;
        let shortest = frozen
            .limbs
            .iter()
            .map(|l| l.length)
            .fold(f64::INFINITY, f64::min);
        let joint = frozen
            .limbs
            .iter()
            .map(|l| vec3::norm(vec3::add(u, cross(theta, l.joint_offset))))
            .fold(0.0, f64::max);
        self.max_joint_displacement_ratio = self.max_joint_displacement_ratio.max(joint / shortest);
        if self.limbs.is_empty() {
            self.limbs = vec![LimbExtremes::default(); frozen.limbs.len()];
        }
        let sections = &system.model.sections;
        let ei = sections.material.youngs_modulus
            * sections
                .cylinder
                .second_moment
                .min(sections.piston.second_moment);
        let yield_strength = sections.material.yield_strength;
        // Euler load of each whole limb, pinned–pinned, with the weaker section.
        let p_cr: [f64; LIMBS] = std::array::from_fn(|i| {
            let length = frozen.limbs[i].length;
            std::f64::consts::PI.powi(2) * ei / (length * length)
        });
        let limbs = &mut self.limbs;
        system.visit_element_stresses(&s.q, |i, n, stress| {
            let (extremes, p_cr) = (&mut limbs[i], p_cr[i]);
            if n > extremes.max_tension_n {
                (extremes.max_tension_n, extremes.max_tension_time_s) = (n, t);
            }
            if -n > extremes.max_compression_n {
                (extremes.max_compression_n, extremes.max_compression_time_s) = (-n, t);
            }
            if n < 0.0 && p_cr / -n < extremes.min_buckling_margin {
                (
                    extremes.min_buckling_margin,
                    extremes.min_buckling_margin_time_s,
                ) = (p_cr / -n, t);
            }
            if stress.normal > extremes.max_stress_pa {
                (extremes.max_stress_pa, extremes.max_stress_time_s) = (stress.normal, t);
            }
            if stress.shear > extremes.max_shear_stress_pa {
                (
                    extremes.max_shear_stress_pa,
                    extremes.max_shear_stress_time_s,
                ) = (stress.shear, t);
            }
            if stress.equivalent > extremes.max_equivalent_stress_pa {
                (
                    extremes.max_equivalent_stress_pa,
                    extremes.max_equivalent_stress_time_s,
                ) = (stress.equivalent, t);
            }
            if stress.equivalent > yield_strength && extremes.first_yield_time_s.is_none() {
                extremes.first_yield_time_s = Some(t);
            }
        });
    }
}

impl Observer<MechanismSystem> for Recorder {
    fn initial(&mut self, s: &State, system: &MechanismSystem) {
        self.mechanism(0, 0.0, s, system);
    }
    fn step(&mut self, step: u64, t: f64, s: &State, system: &MechanismSystem) {
        self.mechanism(step, t, s, system);
    }
    fn stop(&self) -> bool {
        self.stopped_on_yield() || self.cancelled()
    }
    fn reads_prepared(&self) -> bool {
        true
    }
}

impl Observer<DuffingSystem> for Recorder {
    fn initial(&mut self, s: &State, _: &DuffingSystem) {
        self.platform(
            0,
            0.0,
            [s.q[0], 0.0, 0.0],
            [0.0; 3],
            [s.v[0], 0.0, 0.0],
            [0.0; 3],
        );
    }
    fn step(&mut self, step: u64, t: f64, s: &State, _: &DuffingSystem) {
        self.platform(
            step,
            t,
            [s.q[0], 0.0, 0.0],
            [0.0; 3],
            [s.v[0], 0.0, 0.0],
            [0.0; 3],
        );
    }
    fn stop(&self) -> bool {
        self.cancelled()
    }
}
