//! The project's figures, as PNG canvases: loss curves of trained models,
//! the map of a drive coloured by who drove, the map of the network's std
//! along a track, and the paper's driving figure (steering, std, CoV with
//! its threshold, odd counts and mode over time).

mod loss;
mod map;
mod timeseries;

pub use loss::loss_curves;
pub use map::{MapColouring, drive_map};
pub use timeseries::drive_timeseries;
