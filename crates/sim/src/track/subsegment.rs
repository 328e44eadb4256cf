//! Sub-segments: the constant-curvature pieces a segment is cut into (TORCS
//! sub-steps), with their start pose and exact closed-form evaluation. A
//! spiral becomes `n` arcs of radii spaced linearly from R0 to R1 that share
//! one length `l = A / sum(1 / r_k)`, so the turned angle is exactly `A`, as
//! TORCS 1.3.7 builds it.

use serde::{Deserialize, Serialize};

use super::segment::{Segment, Shape, SideStrips};

/// A point on the centreline with its heading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading of the driving direction, rad, counter-clockwise from +x.
    pub heading: f64,
}

/// One constant-curvature piece of the centreline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SubSegment {
    /// Index of the [`Segment`] this piece belongs to.
    pub segment: usize,
    /// Arc length at the start, m.
    pub s0: f64,
    /// Length along the centreline, m.
    pub length: f64,
    /// Signed curvature, 1/m (positive turns left).
    pub curvature: f64,
    /// Pose at the start.
    pub start: Pose2,
    /// Wall offset beyond the left main edge at the start and end, m.
    pub left_strip: [f64; 2],
    /// Wall offset beyond the right main edge at the start and end, m.
    pub right_strip: [f64; 2],
}

impl SubSegment {
    /// The pose at local distance `d` (0..length) along the piece, exactly.
    pub fn pose_at(&self, d: f64) -> Pose2 {
        let h0 = self.start.heading;
        let k = self.curvature;
        let (s0, c0) = h0.sin_cos();
        if k == 0.0 {
            return Pose2 {
                x: self.start.x + d * c0,
                y: self.start.y + d * s0,
                heading: h0,
            };
        }
        let h = h0 + k * d;
        let (s1, c1) = h.sin_cos();
        Pose2 {
            x: self.start.x + (s1 - s0) / k,
            y: self.start.y - (c1 - c0) / k,
            heading: h,
        }
    }

    /// Wall offsets beyond the left and right main edges at local distance
    /// `d`, m (linear in distance, which is linear in angle on an arc).
    pub fn strips_at(&self, d: f64) -> (f64, f64) {
        let f = if self.length > 0.0 {
            (d / self.length).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (
            self.left_strip[0] + (self.left_strip[1] - self.left_strip[0]) * f,
            self.right_strip[0] + (self.right_strip[1] - self.right_strip[0]) * f,
        )
    }

    /// Local distance of the point of this piece (unclamped, on its line or
    /// circle) nearest to `(qx, qy)`, chosen nearest to the range `[a, b]`.
    pub fn nearest_local(&self, qx: f64, qy: f64, a: f64, b: f64) -> f64 {
        let h0 = self.start.heading;
        let (sn, cs) = h0.sin_cos();
        let k = self.curvature;
        if k == 0.0 {
            return (qx - self.start.x) * cs + (qy - self.start.y) * sn;
        }
        // Centre of the circle: start + n0 / k, n0 = (-sin h0, cos h0).
        let cx = self.start.x - sn / k;
        let cy = self.start.y + cs / k;
        let (wx, wy) = (qx - cx, qy - cy);
        if wx == 0.0 && wy == 0.0 {
            return 0.5 * (a + b);
        }
        // The nearest circle point has normal -sign(k) * w_hat; its heading:
        let sg = k.signum();
        let h = (sg * wx).atan2(-sg * wy);
        let dh = (h - h0 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        let period = std::f64::consts::TAU / k.abs();
        let mut d = dh / k;
        let mid = 0.5 * (a + b);
        while d - mid > 0.5 * period {
            d -= period;
        }
        while mid - d > 0.5 * period {
            d += period;
        }
        d
    }
}

/// Cuts `segments` into sub-segments starting from `start`, returning them
/// and the end pose. Widths are validated by the caller.
pub(crate) fn expand(segments: &[Segment], start: Pose2) -> (Vec<SubSegment>, Pose2) {
    let mut out = Vec::new();
    let mut pose = start;
    let mut s = 0.0;
    for (si, seg) in segments.iter().enumerate() {
        let n = seg.steps.max(1) as usize;
        let pieces = pieces_of(&seg.shape, n);
        let total_angle: f64 = pieces.iter().map(|&(l, k)| (l * k).abs()).sum();
        let total_len: f64 = pieces.iter().map(|&(l, _)| l).sum();
        let mut done_angle = 0.0;
        let mut done_len = 0.0;
        for (l, k) in pieces {
            let frac = |angle: f64, len: f64| {
                if total_angle > 0.0 {
                    angle / total_angle
                } else if total_len > 0.0 {
                    len / total_len
                } else {
                    0.0
                }
            };
            let f0 = frac(done_angle, done_len);
            done_angle += (l * k).abs();
            done_len += l;
            let f1 = frac(done_angle, done_len);
            let strip = |st: &SideStrips| [st.wall_beyond_edge(f0), st.wall_beyond_edge(f1)];
            let sub = SubSegment {
                segment: si,
                s0: s,
                length: l,
                curvature: k,
                start: pose,
                left_strip: strip(&seg.left),
                right_strip: strip(&seg.right),
            };
            pose = sub.pose_at(l);
            s += l;
            out.push(sub);
        }
    }
    (out, pose)
}

/// (length, signed curvature) of each of the `n` sub-steps of a shape.
fn pieces_of(shape: &Shape, n: usize) -> Vec<(f64, f64)> {
    match *shape {
        Shape::Straight { length } => vec![(length / n as f64, 0.0); n],
        Shape::Arc {
            turn,
            radius,
            end_radius,
            angle,
        } => {
            let sg = turn.sign();
            if radius == end_radius {
                let l = radius * angle / n as f64;
                vec![(l, sg / radius); n]
            } else if n == 1 {
                // TORCS: a one-step spiral is one arc of radius R0 over the
                // nominal length.
                let l = 0.5 * (radius + end_radius) * angle;
                vec![(l, sg / radius)]
            } else {
                let radii: Vec<f64> = (0..n)
                    .map(|k| radius + k as f64 * (end_radius - radius) / (n - 1) as f64)
                    .collect();
                let inv_sum: f64 = radii.iter().map(|r| 1.0 / r).sum();
                let l = angle / inv_sum;
                radii.into_iter().map(|r| (l, sg / r)).collect()
            }
        }
    }
}
