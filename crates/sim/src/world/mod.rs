//! The rapier2d world: the car body, the chunked wall colliders, stepping, crash, off-track and lap bookkeeping.
