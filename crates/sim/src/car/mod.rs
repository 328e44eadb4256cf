//! The car: `CarParams` (car1-trb1 by default) and the dynamic bicycle model's tire forces.
