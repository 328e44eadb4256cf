//! The SCR-style range finders: [`Lidar`] with [`LidarParams`]. Rays start
//! at the car's centre and stop at the first boundary (main edge by
//! default, or wall) of the stretch of track within a window of the car's
//! arc length, following the track ahead and behind as SCR does; a reading
//! is the range when nothing is hit, and every reading is -1 when the car
//! is off the main track. Optional multiplicative noise N(1, 0.1) from the
//! LIDAR's own seeded RNG. Broken sensors: [`SensorFault`] applied by a
//! [`FaultInjector`].

mod cast;
mod faults;
mod geometry;
mod params;
mod sweep;

pub use faults::{Beams, DeadReading, FaultInjector, FaultKind, SensorFault};
pub use params::{LidarParams, LidarTarget, SCR_ANGLES_DEG, ScanMethod};

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

use crate::error::{Result, SimError};
use crate::track::Track;

/// Where the LIDAR is: the car's centre and heading, and where that is on
/// the track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LidarPose {
    /// x of the car's centre, m.
    pub x: f64,
    /// y of the car's centre, m.
    pub y: f64,
    /// Car yaw, rad (counter-clockwise from +x).
    pub yaw: f64,
    /// Arc length of the car's projection, m.
    pub s: f64,
    /// SCR trackPos of the car (readings are -1 when |trackPos| > 1).
    pub track_pos: f64,
}

/// A LIDAR bound to one track's geometry.
#[derive(Debug)]
pub struct Lidar {
    params: LidarParams,
    geom: geometry::Geometry,
    sweep: sweep::Sweep,
    /// World-frame beam directions (scratch for the cast method).
    dirs: Vec<(f64, f64)>,
    /// Car-frame beam angles, rad.
    angles: Vec<f64>,
    visit: Vec<u32>,
    readings: Vec<f32>,
    rng: StdRng,
    noise: Option<Normal<f64>>,
}

impl Lidar {
    /// Validates `params` and precomputes the track's boundary chunks;
    /// `seed` seeds the noise RNG.
    pub fn new(track: &Track, params: LidarParams, seed: u64) -> Result<Lidar> {
        params.validate()?;
        let angles: Vec<f64> = params.angles_deg.iter().map(|a| a.to_radians()).collect();
        let noise = if params.noise && params.noise_std > 0.0 {
            Some(
                Normal::new(1.0, params.noise_std)
                    .map_err(|e| SimError::param("LidarParams.noise_std", e.to_string()))?,
            )
        } else {
            None
        };
        Ok(Lidar {
            geom: geometry::Geometry::new(
                track,
                params.target,
                params.window_ahead,
                params.window_behind,
            ),
            sweep: sweep::Sweep::new(&angles),
            dirs: vec![(0.0, 0.0); angles.len()],
            readings: vec![params.range as f32; angles.len()],
            visit: Vec::new(),
            rng: StdRng::seed_from_u64(seed),
            angles,
            noise,
            params,
        })
    }

    /// The configuration.
    pub fn params(&self) -> &LidarParams {
        &self.params
    }

    /// Number of beams.
    pub fn beams(&self) -> usize {
        self.angles.len()
    }

    /// Restarts the noise RNG from `seed`.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = StdRng::seed_from_u64(seed);
    }

    /// The last scan, m, one reading per beam in the order of
    /// [`LidarParams::angles_deg`].
    pub fn readings(&self) -> &[f32] {
        &self.readings
    }

    /// Scans from `pose` on `track` (the track the LIDAR was built for) and
    /// returns the readings, m.
    pub fn scan(&mut self, track: &Track, pose: LidarPose) -> &[f32] {
        let on_track = pose.track_pos.abs() <= 1.0;
        if !on_track || !pose.x.is_finite() || !pose.y.is_finite() {
            self.readings.fill(-1.0);
            return &self.readings;
        }
        let range = self.params.range;
        self.geom.visit_order(track, pose.s, &mut self.visit);
        match self.params.method {
            ScanMethod::Sweep => {
                self.sweep
                    .run(&self.geom, &self.visit, pose.x, pose.y, pose.yaw, range);
                for (k, &i) in self.sweep.order.iter().enumerate() {
                    self.readings[i] = self.sweep.best[k] as f32;
                }
            }
            ScanMethod::Cast => {
                for (d, a) in self.dirs.iter_mut().zip(&self.angles) {
                    let (s, c) = (pose.yaw + a).sin_cos();
                    *d = (c, s);
                }
                let best = &mut self.sweep.best;
                best.fill(range);
                cast::scan(&self.geom, &self.visit, pose.x, pose.y, &self.dirs, best);
                for (r, &b) in self.readings.iter_mut().zip(best.iter()) {
                    *r = b as f32;
                }
            }
        }
        if let Some(n) = &self.noise {
            for r in &mut self.readings {
                *r = (*r as f64 * n.sample(&mut self.rng)) as f32;
            }
        }
        &self.readings
    }
}
