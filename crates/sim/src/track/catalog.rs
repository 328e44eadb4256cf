//! Resolving a track name (a project track, `torcs:NAME`, or a path) to a [`crate::track::Track`], and listing what is available.
