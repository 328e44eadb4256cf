//! The TORCS 1.3 track importer: XML (version 3 and 4 files) to a [`crate::track::TrackSpec`], and finding installed TORCS tracks.
