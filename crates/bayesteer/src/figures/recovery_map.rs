//! The map of a takeover check: the track's centreline coloured, stretch
//! by stretch, by the fraction of takeover states the safety driver
//! recovered there (red none, green all; grey where no state was tried).

use bayesteer_sim::Track;

use super::map::MapFrame;
use crate::plot::{Canvas, Rgb};

/// Red at 0, amber at 0.5, green at 1.
fn fraction_colour(f: f64) -> Rgb {
    let f = f.clamp(0.0, 1.0);
    let mix = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
    if f < 0.5 {
        let t = 2.0 * f;
        Rgb(
            mix(215.0, 240.0, t),
            mix(40.0, 180.0, t),
            mix(40.0, 40.0, t),
        )
    } else {
        let t = 2.0 * (f - 0.5);
        Rgb(
            mix(240.0, 40.0, t),
            mix(180.0, 170.0, t),
            mix(40.0, 70.0, t),
        )
    }
}

/// The map of `stretches` ((start s, recovered fraction) of `bin_m`
/// metres each) on `track`, `size` px on its longer side.
pub fn recovery_map(
    track: &Track,
    stretches: &[(f64, f64)],
    bin_m: f64,
    title: &str,
    size: u32,
) -> Canvas {
    let mut frame = MapFrame::new(track, size);
    let proj = frame.proj;
    for &(s0, f) in stretches {
        let n = (bin_m / 2.0).ceil().max(1.0) as usize;
        let pts: Vec<(f32, f32)> = (0..=n)
            .map(|k| {
                let p = track.pose_at(s0 + bin_m * k as f64 / n as f64);
                proj.px(p.x, p.y)
            })
            .collect();
        frame.canvas.polyline(&pts, fraction_colour(f), 4.0);
    }
    frame.finish(track, title);
    frame.gradient_legend(
        fraction_colour,
        "share of takeover states recovered",
        "0 .. 1",
    );
    frame.canvas
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stretches_are_coloured_by_their_fraction() {
        let t = bayesteer_sim::track::catalog::load_track("oakfield").unwrap();
        let all = recovery_map(&t, &[(0.0, 1.0), (100.0, 1.0)], 10.0, "t", 500);
        let none = recovery_map(&t, &[(0.0, 0.0), (100.0, 0.0)], 10.0, "t", 500);
        let (green, red) = (fraction_colour(1.0), fraction_colour(0.0));
        // The legend holds both colours once; the stretches add theirs.
        assert!(all.count_pixels(green) > none.count_pixels(green) + 20);
        assert!(none.count_pixels(red) > all.count_pixels(red) + 20);
    }
}
