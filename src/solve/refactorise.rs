//! The refactorise policy of the integrator in one place (STYLE: the decision isolated, its
//! reasons counted in the solver statistics): K* is factorised anew at every time-unit
//! start, and at every solve once modified Newton has taken [`MODIFIED_SOLVES`] solves.

/// Modified-Newton solves before the full-Newton fallback.
pub const MODIFIED_SOLVES: u32 = 8;

/// Why K* is factorised anew; each reason is counted in [`IntegrationStats`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refactorisation {
    /// The first step of a time unit: the matrices are frozen anew.
    TimeUnit,
    /// Modified Newton took [`MODIFIED_SOLVES`] solves: full Newton from here on.
    FullNewton,
}

/// Where in a step the refactorise policy is asked.
#[derive(Debug, Clone, Copy)]
pub enum Moment {
    /// Before step `step` (from 0) of units of `steps_per_unit` steps.
    StepStart { step: u64, steps_per_unit: u64 },
    /// Before Newton solve `solves` (from 0) of a step.
    Solve { solves: u32 },
}

/// The refactorise policy in one place: a new factorisation at every time-unit start, and
/// one per solve once modified Newton has taken [`MODIFIED_SOLVES`] solves.
pub fn refactorisation(moment: Moment) -> Option<Refactorisation> {
    match moment {
        Moment::StepStart {
            step,
            steps_per_unit,
        } => (step % steps_per_unit == 0).then_some(Refactorisation::TimeUnit),
        Moment::Solve { solves } => {
            (solves >= MODIFIED_SOLVES).then_some(Refactorisation::FullNewton)
        }
    }
}
