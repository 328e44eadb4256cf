//! [`LidarParams`]: beam angles, range, noise, target boundary, how far
//! along the track rays look, and the scan method; with their checks.
//! Serialisable, because a model file records the sensor it was trained
//! with.

use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};

/// The SCR client's 19 default beam angles, degrees (+ left of the car's
/// axis).
pub const SCR_ANGLES_DEG: [f64; 19] = [
    -90.0, -75.0, -60.0, -45.0, -30.0, -20.0, -15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0, 30.0,
    45.0, 60.0, 75.0, 90.0,
];

/// What the rays stop at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LidarTarget {
    /// The main track's edges, as SCR's `track` sensors.
    #[default]
    Edges,
    /// The walls (outer edges of the outermost strips).
    Walls,
}

/// How a scan is computed; both give the same readings (to rounding).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScanMethod {
    /// One angular sweep over the nearby boundary segments, binning each
    /// segment to the beams it spans (fast for any number of beams).
    #[default]
    Sweep,
    /// One parry ray cast per beam against each nearby chunk polyline
    /// whose bounding box the ray meets (the reference).
    Cast,
}

/// Configuration of the range finders.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LidarParams {
    /// Beam angles relative to the car's axis, degrees (+ left); any
    /// order, each in [-180, 180]. Default: SCR's 19.
    pub angles_deg: Vec<f64>,
    /// Maximum range, m; the reading when a beam hits nothing (200).
    pub range: f64,
    /// Whether readings are multiplied by N(1, `noise_std`) draws.
    pub noise: bool,
    /// Standard deviation of the multiplicative noise (0.1, SCR's).
    pub noise_std: f64,
    /// The boundary the rays stop at.
    pub target: LidarTarget,
    /// Arc length ahead of the car whose boundaries rays can hit, m (300).
    pub window_ahead: f64,
    /// Arc length behind the car whose boundaries rays can hit, m (200).
    pub window_behind: f64,
    /// How scans are computed.
    pub method: ScanMethod,
}

impl Default for LidarParams {
    fn default() -> Self {
        LidarParams {
            angles_deg: SCR_ANGLES_DEG.to_vec(),
            range: 200.0,
            noise: false,
            noise_std: 0.1,
            target: LidarTarget::Edges,
            window_ahead: 300.0,
            window_behind: 200.0,
            method: ScanMethod::Sweep,
        }
    }
}

impl LidarParams {
    /// `n` beams spread evenly over [-90, 90] degrees (both ends included).
    pub fn uniform(n: usize) -> LidarParams {
        let angles_deg = match n {
            0 => Vec::new(),
            1 => vec![0.0],
            _ => (0..n)
                .map(|i| -90.0 + 180.0 * i as f64 / (n - 1) as f64)
                .collect(),
        };
        LidarParams {
            angles_deg,
            ..LidarParams::default()
        }
    }

    /// Number of beams.
    pub fn beams(&self) -> usize {
        self.angles_deg.len()
    }

    /// The largest reading a working sensor gives, m: the range, or with
    /// noise on the range times 1 + 6 `noise_std` (a draw beyond six
    /// standard deviations comes once in about 10^9 readings).
    pub fn plausible_max(&self) -> f64 {
        if self.noise {
            self.range * (1.0 + 6.0 * self.noise_std)
        } else {
            self.range
        }
    }

    /// Checks beams, range, noise and windows.
    pub fn validate(&self) -> Result<()> {
        if self.angles_deg.is_empty() {
            return Err(SimError::param(
                "LidarParams.angles_deg",
                "the LIDAR has no beams; give at least one angle",
            ));
        }
        for (i, a) in self.angles_deg.iter().enumerate() {
            if !(a.is_finite() && (-180.0..=180.0).contains(a)) {
                return Err(SimError::param(
                    format!("LidarParams.angles_deg[{i}]"),
                    format!("must be a finite angle in [-180, 180] degrees, got {a}"),
                ));
            }
        }
        if !(self.range.is_finite() && self.range > 0.0) {
            return Err(SimError::param(
                "LidarParams.range",
                format!("must be a positive finite distance (m), got {}", self.range),
            ));
        }
        if !(self.noise_std.is_finite() && self.noise_std >= 0.0) {
            return Err(SimError::param(
                "LidarParams.noise_std",
                format!("must be zero or positive, got {}", self.noise_std),
            ));
        }
        for (name, v) in [
            ("window_ahead", self.window_ahead),
            ("window_behind", self.window_behind),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::param(
                    format!("LidarParams.{name}"),
                    format!("must be zero or a positive finite distance (m), got {v}"),
                ));
            }
        }
        Ok(())
    }
}
