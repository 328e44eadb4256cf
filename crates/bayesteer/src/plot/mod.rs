//! Figures as PNG: a small raster canvas (tiny-skia lines, embedded-graphics
//! text), line charts with axes, legends and thresholds, and the project's
//! figures (loss curves, drive time series, track maps coloured by driver).

mod canvas;
mod chart;
mod ticks;

pub use canvas::{Anchor, Canvas, LineStyle, Rgb, TextSize};
pub use chart::{Band, Chart, HLine, Series, Style, column};
pub use ticks::{label, nice_ticks, padded_range};
