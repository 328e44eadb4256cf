//! What the study tests share: a tiny study config, two short drives per
//! track of a model the study trains in seconds (a small BNN on a few
//! oakfield ticks), so that a test runs the study's whole path quickly.

/// The tiny model section: a BNN of two small hidden layers, three epochs
/// on every 40th tick of one oakfield lap at 50 mph.
const TINY_MODEL: &str = r#"
[models.bnn.train]
kind = "bnn"
track = "oakfield"
speeds_mph = [50.0]
every = 40
hidden = [16, 8]
epochs = 3
patience = 0
"#;

/// A tiny study over `tracks` with `controllers` (TOML arrays' insides),
/// two repeats of `time_limit_s`-second drives, 10 MC samples per tick.
pub fn tiny(tracks: &str, controllers: &str, time_limit_s: f64) -> String {
    format!(
        "tracks = [{tracks}]\nscenarios = [\"nominal\"]\ncontrollers = [{controllers}]\n\
         repeats = 2\ntime_limit_s = {time_limit_s:?}\nsamples = 10\nlog_every = 50\n{TINY_MODEL}"
    )
}
