//! Encoding frames as an animated GIF (the `gif` crate) with one fixed,
//! global palette.
//!
//! A GIF frame holds at most 256 colours. The frames of a drive are mostly
//! flat colours that the program chose, so instead of quantising each
//! frame anew (NeuQuant, slow and a different palette per frame, which
//! flickers) one palette serves every frame: the colours the still parts
//! of the frame use most (the map, the legend), the colours the moving
//! parts are drawn in, and a 6 x 6 x 6 colour cube for the anti-aliased
//! blends in between. A 32 x 32 x 32 lookup table maps any colour to its
//! nearest palette entry. Frames are indexed and LZW-compressed by
//! [`GifFrames::compress`] (on any thread); [`GifFrames::write`] appends
//! them in order.

use std::collections::HashMap;
use std::io::Write;

use anyhow::{Context as _, Result, bail};
use gif::{Encoder, Frame, Repeat};

use crate::plot::{Canvas, Rgb};

/// Palette entries taken from the still picture's most used colours.
const STILL_COLOURS: usize = 24;

/// A palette of at most 256 colours and the nearest entry of every colour.
pub struct Palette {
    /// `[r, g, b, ...]`, the GIF's global colour table.
    rgb: Vec<u8>,
    /// Nearest entry per 5-bit (r, g, b) cell.
    lut: Vec<u8>,
}

impl Palette {
    /// The palette for frames drawn over `still` in the colours `moving`.
    pub fn new(still: &Canvas, moving: &[Rgb]) -> Palette {
        let mut counts: HashMap<Rgb, usize> = HashMap::new();
        for p in still.pixels() {
            *counts.entry(p).or_default() += 1;
        }
        let mut common: Vec<(Rgb, usize)> = counts.into_iter().collect();
        // Most used first; ties by colour, so the palette is always the same.
        common.sort_by_key(|&(c, n)| (std::cmp::Reverse(n), c.0, c.1, c.2));
        let mut colours: Vec<Rgb> = Vec::with_capacity(256);
        let add = |c: Rgb, colours: &mut Vec<Rgb>| {
            if colours.len() < 256 && !colours.contains(&c) {
                colours.push(c);
            }
        };
        for &c in moving {
            add(c, &mut colours);
        }
        for &(c, _) in common.iter().take(STILL_COLOURS) {
            add(c, &mut colours);
        }
        let level = |k: u32| (k * 51) as u8;
        for r in 0..6 {
            for g in 0..6 {
                for b in 0..6 {
                    add(Rgb(level(r), level(g), level(b)), &mut colours);
                }
            }
        }
        let mut lut = vec![0u8; 32 * 32 * 32];
        for (cell, entry) in lut.iter_mut().enumerate() {
            let centre = |shift: usize| (((cell >> shift) & 31) * 8 + 4) as i32;
            let (r, g, b) = (centre(10), centre(5), centre(0));
            let nearest = colours
                .iter()
                .enumerate()
                .min_by_key(|(_, c)| {
                    let d = |a: u8, b: i32| (i32::from(a) - b).pow(2);
                    // Weighted a little towards green, as the eye is.
                    2 * d(c.0, r) + 4 * d(c.1, g) + 3 * d(c.2, b)
                })
                .map_or(0, |(k, _)| k);
            *entry = nearest as u8;
        }
        Palette {
            rgb: colours.iter().flat_map(|c| [c.0, c.1, c.2]).collect(),
            lut,
        }
    }

    /// The palette entry of `c`: `c` itself where it is an entry, else the
    /// nearest to its cell.
    fn index(&self, c: Rgb, exact: &HashMap<Rgb, u8>) -> u8 {
        if let Some(&k) = exact.get(&c) {
            return k;
        }
        let cell =
            (usize::from(c.0 >> 3) << 10) | (usize::from(c.1 >> 3) << 5) | usize::from(c.2 >> 3);
        self.lut[cell]
    }

    /// Every entry and its index.
    fn entries(&self) -> HashMap<Rgb, u8> {
        self.rgb
            .chunks_exact(3)
            .enumerate()
            .map(|(k, c)| (Rgb(c[0], c[1], c[2]), k as u8))
            .collect()
    }
}

/// The frames of one GIF: their palette, size and delay.
pub struct GifFrames {
    palette: Palette,
    exact: HashMap<Rgb, u8>,
    width: u16,
    height: u16,
    /// Delay of each frame, hundredths of a second.
    delay_cs: u16,
}

/// One frame, indexed and LZW-compressed.
pub struct Compressed(Frame<'static>);

impl GifFrames {
    /// Frames of `width` x `height` px shown `delay_cs` hundredths of a
    /// second each, in `palette`.
    pub fn new(palette: Palette, width: u32, height: u32, delay_cs: u16) -> Result<GifFrames> {
        let (Ok(w), Ok(h)) = (u16::try_from(width), u16::try_from(height)) else {
            bail!("a GIF is at most 65535 px on a side; the frames are {width} x {height}");
        };
        let exact = palette.entries();
        Ok(GifFrames {
            palette,
            exact,
            width: w,
            height: h,
            delay_cs,
        })
    }

    /// Indexes and compresses one frame.
    pub fn compress(&self, canvas: &Canvas) -> Compressed {
        let indices: Vec<u8> = canvas
            .pixels()
            .map(|c| self.palette.index(c, &self.exact))
            .collect();
        let mut frame = Frame::from_indexed_pixels(self.width, self.height, indices, None);
        frame.delay = self.delay_cs;
        frame.make_lzw_pre_encoded();
        Compressed(frame)
    }

    /// A GIF encoder over `out` that loops forever.
    pub fn start<W: Write>(&self, out: W) -> Result<Encoder<W>> {
        let mut e = Encoder::new(out, self.width, self.height, &self.palette.rgb)
            .context("cannot start the GIF")?;
        e.set_repeat(Repeat::Infinite)
            .context("cannot write the GIF's loop extension")?;
        Ok(e)
    }

    /// Appends `frame` to the GIF.
    pub fn write<W: Write>(encoder: &mut Encoder<W>, frame: &Compressed) -> Result<()> {
        encoder
            .write_lzw_pre_encoded_frame(&frame.0)
            .context("cannot write a GIF frame")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_colours_map_to_themselves_and_others_to_a_near_one() {
        let mut still = Canvas::new(40, 20);
        still.rect(0.0, 0.0, 20.0, 20.0, Rgb(90, 90, 90), 255);
        let p = Palette::new(&still, &[Rgb::NETWORK, Rgb::SAFETY]);
        let exact = p.entries();
        assert!(p.rgb.len() <= 256 * 3);
        for c in [Rgb::NETWORK, Rgb::SAFETY, Rgb(90, 90, 90), Rgb::WHITE] {
            let k = usize::from(p.index(c, &exact));
            assert_eq!(&p.rgb[3 * k..3 * k + 3], &[c.0, c.1, c.2], "{c:?}");
        }
        let odd = Rgb(120, 33, 201);
        let k = usize::from(p.index(odd, &exact));
        let got = &p.rgb[3 * k..3 * k + 3];
        let far = got
            .iter()
            .zip([odd.0, odd.1, odd.2])
            .map(|(&a, b)| (i32::from(a) - i32::from(b)).abs())
            .max()
            .unwrap();
        assert!(far <= 40, "{odd:?} -> {got:?}");
    }
}
