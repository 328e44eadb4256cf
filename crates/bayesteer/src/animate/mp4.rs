//! Encoding frames as an H.264 MP4 (the `mp4` feature): Cisco's OpenH264
//! encodes each frame (YUV 4:2:0, so a frame of odd width or height is
//! padded to even sides with white), the `mp4` crate writes one video track.
//!
//! The colour conversion ([`YuvConverter`]) runs on any thread; the
//! encoder is sequential, so [`Mp4Frames::write`] takes the frames in order.
//! The track's clock ticks `1000 * fps` times a second and every frame
//! lasts 1000 ticks, exact for any frame rate of up to three decimals. The
//! first frame's SPS and PPS go into the track's `avcC` box, every frame's
//! other NAL units into its sample (each behind its 4-byte length).

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use anyhow::{Context as _, Result, bail};
use mp4::{AvcConfig, MediaConfig, Mp4Config, Mp4Sample, Mp4Writer, TrackConfig, TrackType};
use openh264::encoder::{BitRate, Encoder, EncoderConfig, FrameRate, FrameType};
use openh264::formats::{RgbSliceU8, YUVBuffer};

use crate::plot::{Canvas, Rgb};

/// Ticks of every frame on the track's clock.
const FRAME_TICKS: u32 = 1000;

/// NAL unit types of a sequence and a picture parameter set.
const NAL_SPS: u8 = 7;
const NAL_PPS: u8 = 8;

/// Frames of `width` x `height` px encoded to an MP4 file, in order.
pub struct Mp4Frames {
    /// Frame sides, px, rounded up to even.
    width: u32,
    height: u32,
    timescale: u32,
    encoder: Encoder,
    file: Option<BufWriter<File>>,
    writer: Option<Mp4Writer<BufWriter<File>>>,
    frames: u64,
}

impl Mp4Frames {
    /// An encoder for frames of the canvas size `width` x `height` at
    /// `fps`, writing to `out`.
    pub fn create(out: &Path, width: u32, height: u32, fps: f64) -> Result<Mp4Frames> {
        let even = |v: u32| v + v % 2;
        let (width, height) = (even(width), even(height));
        if width > u32::from(u16::MAX) || height > u32::from(u16::MAX) {
            bail!("frames of {width} x {height} px are too large for an MP4 track");
        }
        let timescale = (fps * f64::from(FRAME_TICKS)).round() as u32;
        // The picture changes little between frames: a bit rate of a
        // tenth of a bit per pixel and frame keeps lines and text sharp.
        let bps = (f64::from(width * height) * fps * 0.1).clamp(200e3, 20e6) as u32;
        let config = EncoderConfig::new()
            .bitrate(BitRate::from_bps(bps))
            .max_frame_rate(FrameRate::from_hz(fps as f32))
            .skip_frames(false);
        let encoder = Encoder::with_api_config(openh264::OpenH264API::from_source(), config)
            .context("cannot start the H.264 encoder")?;
        let file = File::create(out).with_context(|| format!("cannot create {}", out.display()))?;
        Ok(Mp4Frames {
            width,
            height,
            timescale,
            encoder,
            file: Some(BufWriter::new(file)),
            writer: None,
            frames: 0,
        })
    }

    /// What converts the frames for this encoder (on any thread).
    pub fn converter(&self) -> YuvConverter {
        YuvConverter {
            width: self.width as usize,
            height: self.height as usize,
        }
    }

    /// Encodes the next frame and appends it to the track.
    pub fn write(&mut self, frame: &YUVBuffer) -> Result<()> {
        let stream = self
            .encoder
            .encode(frame)
            .context("the H.264 encoder failed")?;
        let is_sync = matches!(stream.frame_type(), FrameType::IDR | FrameType::I);
        let (mut sps, mut pps, mut sample) = (None, None, Vec::new());
        for l in 0..stream.num_layers() {
            let Some(layer) = stream.layer(l) else {
                continue;
            };
            for n in 0..layer.nal_count() {
                let Some(nal) = layer.nal_unit(n).map(strip_start_code) else {
                    continue;
                };
                match nal.first().map(|b| b & 0x1f) {
                    Some(NAL_SPS) => sps = Some(nal.to_vec()),
                    Some(NAL_PPS) => pps = Some(nal.to_vec()),
                    Some(_) => {
                        sample.extend_from_slice(&(nal.len() as u32).to_be_bytes());
                        sample.extend_from_slice(nal);
                    }
                    None => {}
                }
            }
        }
        if self.writer.is_none() {
            let (Some(sps), Some(pps)) = (sps, pps) else {
                bail!("the H.264 encoder's first frame holds no SPS and PPS");
            };
            self.writer = Some(self.start(sps, pps)?);
        }
        let Some(writer) = self.writer.as_mut() else {
            bail!("the MP4 track was not started");
        };
        writer
            .write_sample(
                1,
                &Mp4Sample {
                    start_time: self.frames * u64::from(FRAME_TICKS),
                    duration: FRAME_TICKS,
                    rendering_offset: 0,
                    is_sync,
                    bytes: bytes::Bytes::from(sample),
                },
            )
            .context("cannot write an MP4 sample")?;
        self.frames += 1;
        Ok(())
    }

    /// Writes the file's index; returns the file, flushed.
    pub fn finish(mut self) -> Result<File> {
        let Some(mut writer) = self.writer.take() else {
            bail!("no frame to write");
        };
        writer.write_end().context("cannot finish the MP4 file")?;
        writer
            .into_writer()
            .into_inner()
            .map_err(|e| e.into_error())
            .context("cannot write the MP4 file")
    }

    fn start(&mut self, sps: Vec<u8>, pps: Vec<u8>) -> Result<Mp4Writer<BufWriter<File>>> {
        let Some(file) = self.file.take() else {
            bail!("the MP4 file is gone");
        };
        let brand = |s: &str| s.parse().map_err(|e| anyhow::anyhow!("brand {s}: {e:?}"));
        let config = Mp4Config {
            major_brand: brand("isom")?,
            minor_version: 512,
            compatible_brands: vec![
                brand("isom")?,
                brand("iso2")?,
                brand("avc1")?,
                brand("mp41")?,
            ],
            timescale: self.timescale,
        };
        let mut writer =
            Mp4Writer::write_start(file, &config).context("cannot start the MP4 file")?;
        writer
            .add_track(&TrackConfig {
                track_type: TrackType::Video,
                timescale: self.timescale,
                language: "und".into(),
                media_conf: MediaConfig::AvcConfig(AvcConfig {
                    width: self.width as u16,
                    height: self.height as u16,
                    seq_param_set: sps,
                    pic_param_set: pps,
                }),
            })
            .context("cannot add the MP4 video track")?;
        Ok(writer)
    }
}

/// Converts frames to the encoder's YUV 4:2:0 at its (even) size.
#[derive(Debug, Clone, Copy)]
pub struct YuvConverter {
    width: usize,
    height: usize,
}

impl YuvConverter {
    /// `canvas` converted, padded with white to the encoder's size.
    pub fn convert(&self, canvas: &Canvas) -> YUVBuffer {
        let (w, h) = (self.width, self.height);
        let cw = canvas.width() as usize;
        let Rgb(r, g, b) = Rgb::WHITE;
        let mut rgb: Vec<u8> = std::iter::repeat_n([r, g, b], w * h).flatten().collect();
        for (i, p) in canvas.pixels().enumerate() {
            let (x, y) = (i % cw, i / cw);
            if x < w && y < h {
                let k = 3 * (y * w + x);
                rgb[k..k + 3].copy_from_slice(&[p.0, p.1, p.2]);
            }
        }
        YUVBuffer::from_rgb8_source(RgbSliceU8::new(&rgb, (w, h)))
    }
}

/// A NAL unit without its Annex B start code (`00 00 01` or `00 00 00 01`).
fn strip_start_code(nal: &[u8]) -> &[u8] {
    let zeros = nal.iter().take_while(|&&b| b == 0).count();
    if zeros >= 2 && nal.get(zeros) == Some(&1) {
        &nal[zeros + 1..]
    } else {
        nal
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_codes_of_three_and_four_bytes_are_stripped() {
        assert_eq!(strip_start_code(&[0, 0, 1, 0x67, 5]), &[0x67, 5]);
        assert_eq!(strip_start_code(&[0, 0, 0, 1, 0x68]), &[0x68]);
        assert_eq!(strip_start_code(&[0x65, 0, 0, 1]), &[0x65, 0, 0, 1]);
    }
}
