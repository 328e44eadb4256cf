//! The SCR-style range finders: `LidarParams` and scans against the chunked track boundaries.
