//! Reference problems with exact answers, shared by tests and benches: the forced, damped
//! linear oscillator (closed form), a Runge–Kutta integrator for references of
//! nonlinear ODEs such as the Duffing oscillator, and the reference signals of the chaos
//! indicators (Lorenz x, the logistic map).

use crate::solve::matrix::{Accumulate, SymMatrix};
use crate::solve::system::System;

/// `m x'' + c x' + k x = F cos(Ω t)`, x(0) = x0, x'(0) = v0, as a one-DOF system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    pub mass: f64,
    pub damping: f64,
    pub stiffness: f64,
    pub force: f64,
    pub omega: f64,
}

impl Oscillator {
    /// The exact response from rest, x(0) = x'(0) = 0, for an underdamped oscillator.
    pub fn exact(&self, t: f64) -> f64 {
        let (m, c, k) = (self.mass, self.damping, self.stiffness);
        let w = self.omega;
        // Particular: X cos(Ωt − φ).
        let (re, im) = (k - m * w * w, c * w);
        let denom = re * re + im * im;
        let (a, b) = (self.force * re / denom, self.force * im / denom); // x_p = a cos + b sin
        // Homogeneous: e^{−ζωn t}(C1 cos ωd t + C2 sin ωd t) with x(0) = −a, x'(0) = −bΩ.
        let wn = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let c1 = -a;
        let c2 = (-b * w + zeta * wn * c1) / wd;
        let decay = (-zeta * wn * t).exp();
        a * (w * t).cos() + b * (w * t).sin() + decay * (c1 * (wd * t).cos() + c2 * (wd * t).sin())
    }
}

impl System for Oscillator {
    fn n_dof(&self) -> usize {
        1
    }
    fn structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0)]
    }
    fn nonlinear(&self) -> bool {
        false
    }
    fn begin_unit(&mut self, _t: f64) {}
    fn mass(&self, sink: &mut SymMatrix) {
        sink.add(0, 0, self.mass);
    }
    fn linear_stiffness(&self, sink: &mut SymMatrix) {
        sink.add(0, 0, self.stiffness);
    }
    fn rayleigh(&self) -> (f64, f64) {
        (self.damping / self.mass, 0.0)
    }
    fn tangent(&self, _q: &[f64], sink: &mut SymMatrix) {
        sink.add(0, 0, self.stiffness);
    }
    fn internal_force(&self, q: &[f64], out: &mut [f64]) {
        out[0] = self.stiffness * q[0];
    }
    fn load(&mut self, t: f64, out: &mut [f64]) {
        out[0] = self.force * (self.omega * t).cos();
    }
    fn tangent_mul(&self, _q: &[f64], x: &[f64], out: &mut [f64]) {
        out[0] = self.stiffness * x[0];
    }
}

/// One classical RK4 step of y' = f(t, y) for a 2-state system.
pub fn rk4_step(f: impl Fn(f64, [f64; 2]) -> [f64; 2], t: f64, y: [f64; 2], h: f64) -> [f64; 2] {
    let add = |y: [f64; 2], k: [f64; 2], s: f64| [y[0] + s * k[0], y[1] + s * k[1]];
    let k1 = f(t, y);
    let k2 = f(t + h / 2.0, add(y, k1, h / 2.0));
    let k3 = f(t + h / 2.0, add(y, k2, h / 2.0));
    let k4 = f(t + h, add(y, k3, h));
    [
        y[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        y[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
    ]
}

/// Lorenz (σ = 10, ρ = 28, β = 8/3) x(t) sampled at dt = 0.01 after a transient of 10 s,
/// integrated by RK4 at a tenth of the sample step (λ₁ = 0.906 1/s, Sprott).
pub fn lorenz_x(samples: usize) -> ndarray::Array1<f64> {
    let f = |s: [f64; 3]| {
        [
            10.0 * (s[1] - s[0]),
            s[0] * (28.0 - s[2]) - s[1],
            s[0] * s[1] - 8.0 / 3.0 * s[2],
        ]
    };
    let step = |s: [f64; 3], h: f64| {
        let add =
            |a: [f64; 3], b: [f64; 3], c: f64| [a[0] + c * b[0], a[1] + c * b[1], a[2] + c * b[2]];
        let k1 = f(s);
        let k2 = f(add(s, k1, h / 2.0));
        let k3 = f(add(s, k2, h / 2.0));
        let k4 = f(add(s, k3, h));
        std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    };
    let mut s = [1.0, 1.0, 1.0];
    for _ in 0..10_000 {
        s = step(s, 0.001);
    }
    ndarray::Array1::from_iter((0..samples).map(|_| {
        for _ in 0..10 {
            s = step(s, 0.001);
        }
        s[0]
    }))
}

/// The logistic map x ← r x (1 − x) from 0.3, `n` iterates after 1000 transient ones
/// (r = 3.5: period 4; r = 4: chaotic, λ = ln 2).
pub fn logistic(r: f64, n: usize) -> ndarray::Array1<f64> {
    let mut x = 0.3;
    for _ in 0..1000 {
        x = r * x * (1.0 - x);
    }
    ndarray::Array1::from_iter((0..n).map(|_| {
        x = r * x * (1.0 - x);
        x
    }))
}
