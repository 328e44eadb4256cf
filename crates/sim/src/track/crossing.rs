//! Detecting whether a track crosses itself (non-local edge intersections).
