//! The error type of bayesteer-supervisor: every way its input can be wrong
//! (a trigger string, a configuration, the samples or the time of a tick), each
//! naming the string, parameter or tick at fault. Nothing in this crate panics
//! on user input.

/// Result alias of bayesteer-supervisor.
pub type Result<T, E = SupervisorError> = std::result::Result<T, E>;

/// The trigger forms [`crate::Trigger`] parses, quoted in error messages.
pub const TRIGGER_FORMS: &str = "cov:THRESHOLD (e.g. cov:3), std:THRESHOLD (e.g. std:0.05), relstd:RATIO:FLOOR (e.g. relstd:0.03:0.02), calibrated[:ALPHA] (e.g. calibrated:0.01), risk:HORIZON_S[:ALPHA] (e.g. risk:1), riskp:P, spread[:ALPHA] (e.g. spread:0.001), never, any(A,B,...) or prefer(A,B)";

/// Everything that can go wrong in the supervisor crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SupervisorError {
    /// The name before the first `:` of a trigger string is not a trigger.
    #[error("unknown trigger {name:?} in {input:?}: expected {TRIGGER_FORMS}")]
    UnknownTrigger {
        /// The whole trigger string as given.
        input: String,
        /// The name that was not recognised.
        name: String,
    },
    /// A trigger string names a known trigger but its parameters are wrong.
    #[error("bad trigger {input:?}: {reason}")]
    BadTrigger {
        /// The whole trigger string as given (or the trigger as written back).
        input: String,
        /// What is wrong and what was expected instead.
        reason: String,
    },
    /// A hand-back rule string does not parse, or its parameters are wrong.
    #[error("bad hand-back rule {input:?}: {reason}")]
    BadHandBack {
        /// The whole rule string as given (or the rule as written back).
        input: String,
        /// What is wrong and what was expected instead.
        reason: String,
    },
    /// A tick's context lacks a value the configured rule needs, or holds a
    /// non-finite one.
    #[error("tick context {field}: {reason}")]
    BadContext {
        /// The [`crate::TickContext`] field at fault.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A `calibrated` trigger reached a supervisor without being resolved
    /// against a model's calibration.
    #[error(
        "trigger {trigger:?}: `calibrated` needs a model's stored calibration to become a \
         threshold; resolve it first (bayesteer's drive, eval, study and reproduce do, \
         with the model's file)"
    )]
    UnresolvedCalibrated {
        /// The trigger as written.
        trigger: String,
    },
    /// A `risk` or `spread` trigger reached a supervisor without being
    /// resolved against a model's stored failure predictor.
    #[error(
        "trigger {trigger:?}: `risk` and `spread` need a model's stored failure predictor \
         (made by `bayesteer train-risk`) to become a threshold; resolve them first \
         (bayesteer's drive, eval, study and reproduce do, with the model's file)"
    )]
    UnresolvedRisk {
        /// The trigger as written.
        trigger: String,
    },
    /// A `prefer` trigger reached a supervisor before a model chose its
    /// part.
    #[error(
        "trigger {trigger:?}: `prefer` picks its part by what a model's file holds; resolve it \
         first (bayesteer's drive, eval, study and reproduce do, with the model's file)"
    )]
    UnresolvedPrefer {
        /// The trigger as written.
        trigger: String,
    },
    /// A hysteresis length is zero.
    #[error("{param} must be at least 1 tick, got 0")]
    ZeroTicks {
        /// The configuration field at fault (`on_ticks` or `off_ticks`).
        param: &'static str,
    },
    /// Fewer Monte Carlo samples than a spread needs.
    #[error("need at least {min} MC samples per tick to measure a spread, got {got}")]
    TooFewSamples {
        /// How many samples were given (or configured).
        got: usize,
        /// The least number accepted, [`crate::MIN_SAMPLES`].
        min: usize,
    },
    /// A Monte Carlo sample is NaN or infinite.
    #[error("MC sample {index} is {value}, not a finite number")]
    NonFiniteSample {
        /// Position of the sample in the slice.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A hand-made [`crate::TickMetrics`] holds a value the state machine
    /// must never see.
    #[error("tick metric {field} = {value} is invalid: {expected}")]
    InvalidMetric {
        /// The field at fault.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// The arc length passed with a tick is NaN or infinite.
    #[error("s = {value} at tick {tick} is not a finite number")]
    NonFiniteS {
        /// The tick it came with.
        tick: u64,
        /// Its value.
        value: f64,
    },
    /// Ticks must come one after another: after tick n comes tick n + 1.
    #[error("tick {got} out of order: the tick after {last} must be {expected}")]
    TickOutOfOrder {
        /// The last tick processed.
        last: u64,
        /// The tick that should have come next.
        expected: u64,
        /// The tick that came.
        got: u64,
    },
    /// The run was finished at a tick earlier than one already processed.
    #[error("final tick {got} is before the last tick processed, {last}")]
    FinalTickBeforeLast {
        /// The last tick processed.
        last: u64,
        /// The final tick given to `finish`.
        got: u64,
    },
    /// A sensor description for [`crate::SensorHealth`] that cannot be.
    #[error("bad sensor for the health check: {reason}")]
    BadSensor {
        /// What is wrong.
        reason: String,
    },
    /// A tick or a second `finish` after the run was finished.
    #[error("the run already finished at tick {final_tick}: no tick or finish may follow")]
    Finished {
        /// The final tick given to `finish`.
        final_tick: u64,
    },
}
