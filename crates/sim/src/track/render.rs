//! Drawing a track from above to PNG.
