//! The project's own tracks from tracks/, embedded in the binary.
