//! Sensor faults: [`SensorFault`] (what breaks, on which beams, from when)
//! and [`FaultInjector`] (applies a list of them to each scan, with its own
//! seeded RNG for the noise).
//!
//! A fault is written `KIND[:VALUE]:BEAMS@T`: from simulated time T (s, or
//! with a `ms` / `s` suffix) on, the beams BEAMS (`all`, or indices into
//! [`super::LidarParams::angles_deg`] joined by commas, e.g. `0,9,18`)
//! read:
//!
//! | kind | value | reading |
//! |---|---|---|
//! | `dead` | `max` (default) or `-1` | the maximum range, or -1 |
//! | `stuck` | none | frozen at what it read at T |
//! | `noise` | K >= 1 | times N(1, K σ) with σ the sensor's noise std; on a noisy sensor the extra draw makes the total std K σ |
//! | `bias` | metres | plus the offset |
//! | `dropout` | duration (`200ms`, `0.5s`, `2`) | no scan at all for that long (beams must be `all`) |
//! | `nan` | none | NaN |
//! | `inf` | none | +inf |
//!
//! Noisy and biased readings stay within [0, range] (a real range finder
//! saturates); off-track readings (-1) are left alone by them. `dead`,
//! `stuck`, `nan` and `inf` replace whatever the beam read. Faults apply in
//! the order given. Examples: `nan:9@10`, `dead:0,9,18@20`,
//! `noise:5:all@0`, `bias:2.0:9@5`, `dropout:200ms:all@10`.

use std::fmt;
use std::str::FromStr;

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::{Result, SimError};

/// What a faulty beam reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// The maximum range (`max`) or -1 (`-1`).
    Dead(DeadReading),
    /// Frozen at the value read when the fault began.
    Stuck,
    /// Multiplicative noise with the std multiplied by this factor (>= 1).
    Noise(f64),
    /// An offset, m.
    Bias(f64),
    /// The whole scan missing for this many seconds.
    Dropout(f64),
    /// NaN.
    Nan,
    /// +infinity.
    Inf,
}

/// What a dead beam reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeadReading {
    /// The maximum range (nothing seen).
    Max,
    /// -1 (as SCR reads off the track).
    MinusOne,
}

/// Which beams a fault hits.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Beams {
    /// Every beam.
    All,
    /// These beam indices, in the order given.
    List(Vec<usize>),
}

/// One sensor fault: a kind, the beams it hits, the time it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorFault {
    /// What the beams read.
    pub kind: FaultKind,
    /// Which beams.
    pub beams: Beams,
    /// Simulated time the fault starts, s.
    pub start_s: f64,
}

fn bad(spec: &str, message: impl fmt::Display) -> SimError {
    SimError::param(
        format!("sensor fault \"{spec}\""),
        format!(
            "{message} (a fault is KIND[:VALUE]:BEAMS@T, e.g. nan:9@10, dead:0,9,18@20, \
             noise:5:all@0, bias:2.0:9@5, dropout:200ms:all@10; kinds: dead, stuck, noise, \
             bias, dropout, nan, inf)"
        ),
    )
}

/// A time: seconds, or with an `ms` or `s` suffix.
fn parse_time(s: &str) -> Option<f64> {
    let s = s.trim();
    let (num, scale) = if let Some(n) = s.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = s.strip_suffix('s') {
        (n, 1.0)
    } else {
        (s, 1.0)
    };
    let v: f64 = num.trim().parse().ok()?;
    (v.is_finite() && v >= 0.0).then_some(v * scale)
}

fn parse_beams(spec: &str, s: &str) -> Result<Beams> {
    if s.trim() == "all" {
        return Ok(Beams::All);
    }
    let list = s
        .split(',')
        .map(|b| {
            b.trim().parse::<usize>().map_err(|_| {
                bad(
                    spec,
                    format!("beam \"{b}\" is not a beam index (0, 1, ...) or \"all\""),
                )
            })
        })
        .collect::<Result<Vec<usize>>>()?;
    Ok(Beams::List(list))
}

impl FromStr for SensorFault {
    type Err = SimError;

    fn from_str(spec: &str) -> Result<SensorFault> {
        let (head, at) = spec
            .rsplit_once('@')
            .ok_or_else(|| bad(spec, "no start time: end it with @T (seconds)"))?;
        let start_s = parse_time(at).ok_or_else(|| {
            bad(
                spec,
                format!("start time \"{at}\" is not a time >= 0 (s, or with ms / s)"),
            )
        })?;
        let parts: Vec<&str> = head.split(':').collect();
        let (kind, value, beams) = match parts.as_slice() {
            [k, b] => (*k, None, *b),
            [k, v, b] => (*k, Some(*v), *b),
            _ => return Err(bad(spec, "expected KIND:BEAMS@T or KIND:VALUE:BEAMS@T")),
        };
        let beams = parse_beams(spec, beams)?;
        let number = |what: &str| -> Result<f64> {
            let v = value.ok_or_else(|| bad(spec, format!("{kind} needs a {what}")))?;
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(spec, format!("{what} \"{v}\" is not a finite number")))
        };
        let no_value = || -> Result<()> {
            match value {
                None => Ok(()),
                Some(v) => Err(bad(spec, format!("{kind} takes no value, got \"{v}\""))),
            }
        };
        let kind = match kind.trim() {
            "dead" => FaultKind::Dead(match value.map(str::trim) {
                None | Some("max") => DeadReading::Max,
                Some("-1") => DeadReading::MinusOne,
                Some(v) => {
                    return Err(bad(
                        spec,
                        format!("a dead beam reads max or -1, got \"{v}\""),
                    ));
                }
            }),
            "stuck" => {
                no_value()?;
                FaultKind::Stuck
            }
            "noise" => {
                let k = number("std factor")?;
                if k < 1.0 {
                    return Err(bad(
                        spec,
                        format!("the noise std factor must be at least 1, got {k}"),
                    ));
                }
                FaultKind::Noise(k)
            }
            "bias" => FaultKind::Bias(number("offset in m")?),
            "dropout" => {
                let v = value.ok_or_else(|| bad(spec, "dropout needs a duration, e.g. 200ms"))?;
                let d = parse_time(v)
                    .filter(|d| *d > 0.0)
                    .ok_or_else(|| bad(spec, format!("duration \"{v}\" is not a positive time")))?;
                if beams != Beams::All {
                    return Err(bad(
                        spec,
                        "a dropout loses the whole scan: its beams must be \"all\"",
                    ));
                }
                FaultKind::Dropout(d)
            }
            "nan" => {
                no_value()?;
                FaultKind::Nan
            }
            "inf" => {
                no_value()?;
                FaultKind::Inf
            }
            other => return Err(bad(spec, format!("unknown kind \"{other}\""))),
        };
        if let Beams::List(l) = &beams
            && l.is_empty()
        {
            return Err(bad(spec, "no beams given"));
        }
        Ok(SensorFault {
            kind,
            beams,
            start_s,
        })
    }
}

impl fmt::Display for SensorFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.kind {
            FaultKind::Dead(DeadReading::Max) => write!(f, "dead")?,
            FaultKind::Dead(DeadReading::MinusOne) => write!(f, "dead:-1")?,
            FaultKind::Stuck => write!(f, "stuck")?,
            FaultKind::Noise(k) => write!(f, "noise:{k}")?,
            FaultKind::Bias(b) => write!(f, "bias:{b}")?,
            FaultKind::Dropout(d) => write!(f, "dropout:{d}s")?,
            FaultKind::Nan => write!(f, "nan")?,
            FaultKind::Inf => write!(f, "inf")?,
        }
        match &self.beams {
            Beams::All => write!(f, ":all")?,
            Beams::List(l) => {
                let l: Vec<String> = l.iter().map(usize::to_string).collect();
                write!(f, ":{}", l.join(","))?;
            }
        }
        write!(f, "@{}", self.start_s)
    }
}

impl Serialize for SensorFault {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for SensorFault {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

impl SensorFault {
    /// Fails when the fault names a beam a sensor of `beams` beams lacks.
    pub fn check_beams(&self, beams: usize) -> Result<()> {
        if let Beams::List(l) = &self.beams
            && let Some(b) = l.iter().find(|&&b| b >= beams)
        {
            return Err(SimError::param(
                format!("sensor fault \"{self}\""),
                format!(
                    "names beam {b} but the sensor has {beams} beams (0 to {})",
                    beams.saturating_sub(1)
                ),
            ));
        }
        Ok(())
    }

    /// Whether the fault is on at time `t`, s (a dropout only for its
    /// duration).
    pub fn active(&self, t: f64) -> bool {
        match self.kind {
            FaultKind::Dropout(d) => t >= self.start_s && t < self.start_s + d,
            _ => t >= self.start_s,
        }
    }

    fn hits(&self, beam: usize) -> bool {
        match &self.beams {
            Beams::All => true,
            Beams::List(l) => l.contains(&beam),
        }
    }
}

/// Applies faults to scans: one per drive, fed every tick in time order.
#[derive(Debug)]
pub struct FaultInjector {
    faults: Vec<SensorFault>,
    /// Per fault, the readings frozen by a `stuck` fault (one per beam).
    frozen: Vec<Option<Vec<f32>>>,
    range: f32,
    noise_std: f64,
    sensor_noisy: bool,
    rng: StdRng,
}

impl FaultInjector {
    /// An injector for a sensor of `beams` beams, maximum range `range` m,
    /// noise std `noise_std` (on when `sensor_noisy`); `seed` seeds its own
    /// RNG. Fails naming any fault that names a beam the sensor lacks.
    pub fn new(
        faults: Vec<SensorFault>,
        beams: usize,
        range: f64,
        noise_std: f64,
        sensor_noisy: bool,
        seed: u64,
    ) -> Result<FaultInjector> {
        for f in &faults {
            f.check_beams(beams)?;
        }
        Ok(FaultInjector {
            frozen: vec![None; faults.len()],
            faults,
            range: range as f32,
            noise_std,
            sensor_noisy,
            rng: StdRng::seed_from_u64(seed),
        })
    }

    /// Whether there are no faults at all.
    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    /// Applies the faults on at time `t` to `scan` (one reading per beam);
    /// a dropout leaves `scan` empty (no scan arrived).
    pub fn apply(&mut self, t: f64, scan: &mut Vec<f32>) {
        for (i, f) in self.faults.iter().enumerate() {
            if scan.is_empty() {
                return;
            }
            if !f.active(t) {
                continue;
            }
            match f.kind {
                FaultKind::Dropout(_) => scan.clear(),
                FaultKind::Stuck => {
                    let frozen = self.frozen[i].get_or_insert_with(|| scan.clone());
                    for (b, r) in scan.iter_mut().enumerate() {
                        if f.hits(b) {
                            *r = frozen[b];
                        }
                    }
                }
                FaultKind::Noise(k) => {
                    let std = if self.sensor_noisy {
                        self.noise_std * (k * k - 1.0).sqrt()
                    } else {
                        self.noise_std * k
                    };
                    let Ok(n) = Normal::new(1.0, std) else {
                        continue;
                    };
                    for (b, r) in scan.iter_mut().enumerate() {
                        if f.hits(b) && *r >= 0.0 {
                            let v = (*r as f64 * n.sample(&mut self.rng)) as f32;
                            *r = v.clamp(0.0, self.range);
                        }
                    }
                }
                FaultKind::Bias(off) => {
                    for (b, r) in scan.iter_mut().enumerate() {
                        if f.hits(b) && *r >= 0.0 {
                            *r = (*r + off as f32).clamp(0.0, self.range);
                        }
                    }
                }
                FaultKind::Dead(d) => {
                    let v = match d {
                        DeadReading::Max => self.range,
                        DeadReading::MinusOne => -1.0,
                    };
                    set(f, scan, v);
                }
                FaultKind::Nan => set(f, scan, f32::NAN),
                FaultKind::Inf => set(f, scan, f32::INFINITY),
            }
        }
    }
}

fn set(f: &SensorFault, scan: &mut [f32], v: f32) {
    for (b, r) in scan.iter_mut().enumerate() {
        if f.hits(b) {
            *r = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> SensorFault {
        s.parse().unwrap_or_else(|e| panic!("{s}: {e}"))
    }

    #[test]
    fn the_examples_parse_and_round_trip() {
        for s in [
            "nan:9@10",
            "dead:0,9,18@20",
            "noise:5:all@0",
            "bias:2.0:9@5",
            "dropout:200ms:all@10",
            "dead:-1:3@0.5",
            "dead:max:all@1",
            "stuck:1,2@3",
            "inf:all@0",
            "bias:-0.3:0@250ms",
        ] {
            let f = p(s);
            let again = p(&f.to_string());
            assert_eq!(f, again, "{s} -> {f}");
        }
        assert_eq!(p("nan:9@10").to_string(), "nan:9@10");
        assert_eq!(p("dropout:200ms:all@10").kind, FaultKind::Dropout(0.2));
        assert_eq!(p("bias:2.0:9@5").to_string(), "bias:2:9@5");
        assert_eq!(p("dead:0,9,18@20").beams, Beams::List(vec![0, 9, 18]));
    }

    #[test]
    fn bad_specs_are_refused_with_what_is_wrong() {
        for (s, want) in [
            ("nan:9", "no start time"),
            ("nan:9@soon", "start time"),
            ("nan:9@-1", "start time"),
            ("melt:9@1", "unknown kind \"melt\""),
            ("nan:x@1", "beam \"x\""),
            ("nan:@1", "beam \"\""),
            ("noise:all@1", "needs a std factor"),
            ("noise:0.5:all@1", "at least 1"),
            ("bias:lots:9@1", "not a finite number"),
            ("bias:nan:9@1", "not a finite number"),
            ("dead:7:1@1", "max or -1"),
            ("dropout:200ms:3@1", "must be \"all\""),
            ("dropout:0ms:all@1", "positive time"),
            ("nan:2:3@1", "takes no value"),
            ("a:b:c:d@1", "expected KIND"),
            ("", "no start time"),
        ] {
            let e = s.parse::<SensorFault>().unwrap_err().to_string();
            assert!(
                e.contains(want) && e.contains(&format!("\"{s}\"")),
                "{s}: {e}"
            );
        }
    }

    #[test]
    fn a_beam_the_sensor_lacks_is_refused() {
        let e = FaultInjector::new(vec![p("nan:19@1")], 19, 200.0, 0.1, false, 0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("beam 19") && e.contains("19 beams"), "{e}");
        assert!(FaultInjector::new(vec![p("nan:18@1")], 19, 200.0, 0.1, false, 0).is_ok());
    }

    fn run(spec: &str, times: &[f64]) -> Vec<Vec<f32>> {
        let mut inj = FaultInjector::new(vec![p(spec)], 3, 200.0, 0.1, false, 7).unwrap();
        times
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let mut scan = vec![10.0 + i as f32, 20.0, 30.0];
                inj.apply(t, &mut scan);
                scan
            })
            .collect()
    }

    #[test]
    fn each_kind_reads_as_documented() {
        assert_eq!(run("dead:1@1", &[0.0, 1.0])[1], vec![11.0, 200.0, 30.0]);
        assert_eq!(run("dead:-1:all@0", &[0.0])[0], vec![-1.0; 3]);
        let stuck = run("stuck:0@1", &[0.0, 1.0, 2.0, 3.0]);
        assert_eq!(stuck[0][0], 10.0);
        assert_eq!((stuck[2][0], stuck[3][0]), (11.0, 11.0), "frozen at T");
        assert_eq!(run("bias:2.5:2@0", &[0.0])[0], vec![10.0, 20.0, 32.5]);
        assert_eq!(run("bias:500:2@0", &[0.0])[0][2], 200.0, "saturates");
        let nan = run("nan:1@0", &[0.0]);
        assert!(nan[0][1].is_nan() && nan[0][0] == 10.0);
        assert_eq!(run("inf:0@0", &[0.0])[0][0], f32::INFINITY);
        let drop = run("dropout:10ms:all@1", &[0.998, 1.0, 1.009, 1.02]);
        let lens: Vec<usize> = drop.iter().map(Vec::len).collect();
        assert_eq!(lens, vec![3, 0, 0, 3]);
    }

    #[test]
    fn noise_is_seeded_and_plausible() {
        let times: Vec<f64> = (0..2000).map(|i| i as f64 * 0.002).collect();
        let a = run("noise:3:all@0", &times);
        assert_eq!(a, run("noise:3:all@0", &times), "same seed, same readings");
        let rel: Vec<f64> = a.iter().map(|s| s[1] as f64 / 20.0 - 1.0).collect();
        let std = (rel.iter().map(|r| r * r).sum::<f64>() / rel.len() as f64).sqrt();
        assert!((std - 0.3).abs() < 0.03, "std {std}, want 3 x 0.1");
        assert!(a.iter().flatten().all(|r| (0.0..=200.0).contains(r)));
    }

    #[test]
    fn off_track_readings_are_left_to_plausible_faults() {
        let mut inj = FaultInjector::new(
            vec![p("bias:2:all@0"), p("noise:5:all@0")],
            2,
            200.0,
            0.1,
            true,
            1,
        )
        .unwrap();
        let mut scan = vec![-1.0, -1.0];
        inj.apply(0.0, &mut scan);
        assert_eq!(scan, vec![-1.0, -1.0]);
    }
}
