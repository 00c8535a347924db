//! The Newmark integration constants a0…a7 (MODEL.md §8, paper Step 3) and the two
//! combinations every stepped quantity goes through: Step 5's right-hand-side vectors and
//! Step 7's kinematic update — shared by the integrator, the tangent vectors and the twin.

use super::system::Dynamic;

/// The integration constants a0…a7 of Step 3, for step dt and γ = λ1, β = λ2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewmarkConstants {
    pub a: [f64; 8],
}

impl NewmarkConstants {
    /// D = a0 M + a1 C = d_m M + d_k K_L for a system's Rayleigh (a_M, a_K): what every
    /// unit's K*, Newton residual and pre-summed element matrices use.
    pub fn dynamic(&self, rayleigh: (f64, f64)) -> Dynamic {
        Dynamic::new(self.a[0], self.a[1], rayleigh)
    }

    pub fn new(dt: f64, gamma: f64, beta: f64) -> Self {
        NewmarkConstants {
            a: [
                1.0 / (beta * dt * dt),
                gamma / (beta * dt),
                1.0 / (beta * dt),
                1.0 / (2.0 * beta) - 1.0,
                gamma / beta - 1.0,
                dt * (gamma / (2.0 * beta) - 1.0),
                dt * (1.0 - gamma),
                gamma * dt,
            ],
        }
    }

    /// Step 5's combinations: `inertia = a0 q + a2 q̇ + a3 q̈` (multiplied by M) and
    /// `damping = a1 q + a4 q̇ + a5 q̈` (multiplied by C), for states and tangent vectors.
    pub fn step5(
        &self,
        q: &[f64],
        v: &[f64],
        acc: &[f64],
        inertia: &mut [f64],
        damping: &mut [f64],
    ) {
        let a = &self.a;
        let n = q.len();
        let (v, acc, inertia, damping) = (&v[..n], &acc[..n], &mut inertia[..n], &mut damping[..n]);
        for i in 0..n {
            inertia[i] = a[0] * q[i] + a[2] * v[i] + a[3] * acc[i];
            damping[i] = a[1] * q[i] + a[4] * v[i] + a[5] * acc[i];
        }
    }

    /// Step 7 for one component: from (q, q̇, q̈) and the new q', the new (q̇', q̈'):
    /// q̈' = a0 (q' − q) − a2 q̇ − a3 q̈,  q̇' = q̇ + a6 q̈ + a7 q̈' — for states and tangent
    /// vectors alike.
    #[inline]
    pub fn step7(&self, q: f64, v: f64, acc: f64, q_new: f64) -> (f64, f64) {
        let a = &self.a;
        let acc_new = a[0] * (q_new - q) - a[2] * v - a[3] * acc;
        (v + a[6] * acc + a[7] * acc_new, acc_new)
    }
}
