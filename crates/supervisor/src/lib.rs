//! # bayesteer-supervisor
//!
//! Watches the Monte Carlo spread of the network's steering and decides who
//! drives: per-tick uncertainty metrics (mean, std, coefficient of variation,
//! odd counts), named triggers, and the handover state machine with
//! hysteresis. Pure: it sees numbers per tick and the tick index, never a
//! clock or a model.
