//! What a case's integration is told (MODEL.md §8): the simulation parameters with their
//! defaults, how it starts, which linear solver, and the integrator's own settings
//! derived from them.

/// How the integration starts (MODEL.md §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// q solves f_int(q) = Q(0), q̇ = 0 (the default).
    Static,
    /// q = q̇ = 0, a suddenly applied load (the paper's most likely reading).
    Rest,
}

/// Which linear solver factorises the effective stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    Sparse,
    Dense,
}

/// Time integration settings (MODEL.md §8).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationParams {
    /// Simulated time, s (1 for the mechanism).
    pub duration: f64,
    /// Newmark step, s (1e−4 for the mechanism).
    pub dt: f64,
    /// Length of a time unit with frozen matrices, s (1e−3; a whole multiple of dt).
    pub time_unit: f64,
    /// Newmark γ = λ1 (1/2).
    pub newmark_gamma: f64,
    /// Newmark β = λ2 (1/4).
    pub newmark_beta: f64,
    pub initial: Initial,
    /// Geometric nonlinearity of the limbs (MODEL.md §4).
    pub nonlinear: bool,
    /// Gravity in {A}, m/s² ((−9.81, 0, 0): x is the base normal).
    pub gravity: Vec<f64>,
    /// |g| set over `gravity`'s length, m/s² (`None`: `gravity` as given); the direction
    /// stays `gravity`'s.
    pub gravity_magnitude: Option<f64>,
    pub solver: Solver,
    /// End a mechanism case at its first limb yield (false): its motion beyond cannot
    /// happen in an elastic limb.
    pub stop_on_yield: bool,
    /// A wall-clock limit per case, s (`None`: none): a case over it ends as `timeout`
    /// with the simulated time it reached. Not physics: outside the case id.
    pub max_wall_time: Option<f64>,
}

impl SimulationParams {
    /// The mechanism's defaults (MODEL.md §8).
    pub fn mechanism() -> Self {
        SimulationParams {
            duration: 1.0,
            dt: 1e-4,
            time_unit: 1e-3,
            newmark_gamma: 0.5,
            newmark_beta: 0.25,
            initial: Initial::Static,
            nonlinear: true,
            gravity: vec![-9.81, 0.0, 0.0],
            gravity_magnitude: None,
            solver: Solver::Sparse,
            stop_on_yield: false,
            max_wall_time: None,
        }
    }

    /// The Duffing oscillator's defaults, our choice: h = 2π/200 (MODEL.md §11), 100
    /// forcing periods, from rest (the double well has no unique static state), matrices
    /// refreshed every step.
    pub fn duffing() -> Self {
        SimulationParams {
            duration: 200.0 * std::f64::consts::PI,
            dt: 2.0 * std::f64::consts::PI / 200.0,
            time_unit: 2.0 * std::f64::consts::PI / 200.0,
            initial: Initial::Rest,
            gravity: vec![0.0, 0.0, 0.0],
            ..Self::mechanism()
        }
    }

    /// The gravity vector in effect: `gravity`, scaled to `gravity_magnitude` when set.
    pub fn effective_gravity(&self) -> [f64; 3] {
        let g = [self.gravity[0], self.gravity[1], self.gravity[2]];
        match self.gravity_magnitude {
            None => g,
            Some(magnitude) => {
                let length = g.iter().map(|x| x * x).sum::<f64>().sqrt();
                g.map(|x| x / length * magnitude)
            }
        }
    }

    /// |g| in effect, m/s².
    pub fn gravity_length(&self) -> f64 {
        self.gravity_magnitude
            .unwrap_or_else(|| self.gravity.iter().map(|x| x * x).sum::<f64>().sqrt())
    }

    /// Number of steps: t_n = n·dt for n = 0..=steps, the last step time ≤ duration.
    pub fn steps(&self) -> u64 {
        (self.duration / self.dt * (1.0 + 1e-12)).floor() as u64
    }

    /// Steps per time unit, `round(time_unit / dt)`, at least 1.
    pub fn steps_per_unit(&self) -> u64 {
        ((self.time_unit / self.dt).round() as u64).max(1)
    }
}

/// What the integrator needs from a case's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct NewmarkSettings {
    pub dt: f64,
    pub steps: u64,
    pub steps_per_unit: u64,
    pub gamma: f64,
    pub beta: f64,
    pub initial: Initial,
    pub solver: Solver,
}

impl NewmarkSettings {
    pub fn from_simulation(s: &SimulationParams) -> Self {
        NewmarkSettings {
            dt: s.dt,
            steps: s.steps(),
            steps_per_unit: s.steps_per_unit(),
            gamma: s.newmark_gamma,
            beta: s.newmark_beta,
            initial: s.initial,
            solver: s.solver,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_counts_do_not_lose_the_last_step_to_rounding() {
        let sim = SimulationParams::mechanism();
        assert_eq!(sim.steps(), 10_000);
        assert_eq!(sim.steps_per_unit(), 10);
    }
}
