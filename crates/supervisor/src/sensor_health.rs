//! Sensor health: whether a scan is one a working range finder could have
//! produced, checked before the network is asked.
//!
//! A scan is impossible when it is missing (no readings), has the wrong
//! number of readings, holds a NaN or an infinity, a reading beyond the
//! largest plausible range, or a negative reading other than the SCR
//! off-track scan (every reading exactly -1). An impossible scan hands the
//! wheel over at once ([`crate::Supervisor::sensor_fault`], reason
//! `sensor`) and the network is not fed it. Plausible but wrong readings (a
//! stuck, biased or noisy beam) pass: they are left to the uncertainty.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::error::{Result, SupervisorError};

/// Why a scan is impossible; beams are indices into the scan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "fault", rename_all = "snake_case")]
pub enum ScanFault {
    /// No scan arrived (no readings at all).
    Missing,
    /// A scan with another number of readings than the sensor has beams.
    WrongLength {
        /// Readings in the scan.
        got: u32,
        /// Beams of the sensor.
        want: u32,
    },
    /// A reading is NaN or infinite.
    NonFinite {
        /// The first such beam.
        beam: u32,
    },
    /// A reading beyond the largest plausible range.
    BeyondRange {
        /// The first such beam.
        beam: u32,
    },
    /// A negative reading in a scan that is not the off-track all -1.
    Negative {
        /// The first such beam.
        beam: u32,
    },
}

impl fmt::Display for ScanFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScanFault::Missing => write!(f, "no scan arrived"),
            ScanFault::WrongLength { got, want } => {
                write!(f, "a scan of {got} readings from a sensor of {want} beams")
            }
            ScanFault::NonFinite { beam } => write!(f, "beam {beam} is not a finite number"),
            ScanFault::BeyondRange { beam } => {
                write!(f, "beam {beam} reads beyond the sensor's range")
            }
            ScanFault::Negative { beam } => {
                write!(
                    f,
                    "beam {beam} reads negative in a scan that is not off-track"
                )
            }
        }
    }
}

/// The check of one sensor: its beam count and largest plausible reading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorHealth {
    /// Beams of the sensor.
    pub beams: usize,
    /// The largest reading a working sensor gives, m: its range, or more
    /// when its readings carry multiplicative noise.
    pub max_range: f64,
}

impl SensorHealth {
    /// A check for `beams` beams reading at most `max_range` m; both must
    /// be positive (and the range finite).
    pub fn new(beams: usize, max_range: f64) -> Result<SensorHealth> {
        if beams == 0 {
            return Err(SupervisorError::BadSensor {
                reason: "the sensor has no beams".into(),
            });
        }
        if !(max_range.is_finite() && max_range > 0.0) {
            return Err(SupervisorError::BadSensor {
                reason: format!("the largest range must be positive and finite, got {max_range}"),
            });
        }
        Ok(SensorHealth { beams, max_range })
    }

    /// `None` when `scan` is one the sensor could have produced, else why
    /// not (the first fault found, beams in order).
    pub fn check(&self, scan: &[f32]) -> Option<ScanFault> {
        if scan.is_empty() {
            return Some(ScanFault::Missing);
        }
        if scan.len() != self.beams {
            return Some(ScanFault::WrongLength {
                got: u32::try_from(scan.len()).unwrap_or(u32::MAX),
                want: u32::try_from(self.beams).unwrap_or(u32::MAX),
            });
        }
        let beam = |i: usize| u32::try_from(i).unwrap_or(u32::MAX);
        if let Some(i) = scan.iter().position(|r| !r.is_finite()) {
            return Some(ScanFault::NonFinite { beam: beam(i) });
        }
        if let Some(i) = scan.iter().position(|&r| f64::from(r) > self.max_range) {
            return Some(ScanFault::BeyondRange { beam: beam(i) });
        }
        let off_track = scan.iter().all(|&r| r == -1.0);
        if !off_track && let Some(i) = scan.iter().position(|&r| r < 0.0) {
            return Some(ScanFault::Negative { beam: beam(i) });
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn health() -> SensorHealth {
        SensorHealth::new(4, 200.0).unwrap()
    }

    #[test]
    fn working_scans_pass() {
        let h = health();
        assert_eq!(h.check(&[1.0, 200.0, 0.0, 57.5]), None);
        assert_eq!(h.check(&[-1.0; 4]), None, "SCR's off-track scan");
    }

    #[test]
    fn each_impossible_scan_is_named() {
        let h = health();
        assert_eq!(h.check(&[]), Some(ScanFault::Missing));
        assert_eq!(
            h.check(&[1.0; 3]),
            Some(ScanFault::WrongLength { got: 3, want: 4 })
        );
        assert_eq!(
            h.check(&[1.0, 2.0, f32::NAN, 3.0]),
            Some(ScanFault::NonFinite { beam: 2 })
        );
        assert_eq!(
            h.check(&[f32::INFINITY, 2.0, 1.0, 3.0]),
            Some(ScanFault::NonFinite { beam: 0 })
        );
        assert_eq!(
            h.check(&[1.0, 200.5, 1.0, 3.0]),
            Some(ScanFault::BeyondRange { beam: 1 })
        );
        assert_eq!(
            h.check(&[1.0, 2.0, 1.0, -1.0]),
            Some(ScanFault::Negative { beam: 3 }),
            "one -1 among readings is not the off-track scan"
        );
        assert_eq!(h.check(&[-0.5; 4]), Some(ScanFault::Negative { beam: 0 }));
    }

    #[test]
    fn a_bad_sensor_description_is_an_error() {
        assert!(SensorHealth::new(0, 200.0).is_err());
        assert!(SensorHealth::new(19, f64::NAN).is_err());
        assert!(SensorHealth::new(19, -3.0).is_err());
    }
}
