//! The summary figures of a track (`bayesteer tracks info`).
