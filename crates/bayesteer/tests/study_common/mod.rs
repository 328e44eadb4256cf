//! What the study tests share: a tiny study config, two short drives per
//! track of a model the study trains in seconds (a small BNN on a few
//! oakfield ticks), so that a test runs the study's whole path quickly.

/// The tiny model's fields (a `train` section's, which a `dagger` section
/// shares): a BNN of two small hidden layers, three epochs on every 40th
/// tick of one oakfield lap at 50 mph.
pub const TINY_MODEL_FIELDS: &str = r#"kind = "bnn"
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
         repeats = 2\ntime_limit_s = {time_limit_s:?}\nsamples = 10\nlog_every = 50\n\n\
         [models.bnn.train]\n{TINY_MODEL_FIELDS}"
    )
}
