//! The project's figures, as PNG canvases: loss curves of trained models,
//! the map of a drive coloured by who drove, the map of the network's std
//! along a track, and the paper's driving figure (steering, std, CoV with
//! its threshold, odd counts and mode over time), the map of a takeover
//! check (recovered share by stretch), and the plain map of a track
//! (`bayesteer tracks render`).

mod loss;
mod map;
mod recovery_map;
mod timeseries;
pub mod track_render;

pub use loss::loss_curves;
pub use map::{MapColouring, drive_map};
pub(crate) use map::{MapFrame, MapProjection, handover_marker};
pub use recovery_map::recovery_map;
pub use timeseries::drive_timeseries;
pub(crate) use timeseries::manual_bands;
pub use track_render::{RenderParams, render_png, render_png_bytes};
