//! `animate` on the log of a real drive of a project track with a
//! handover: the frames show the car where the log puts it and colour the
//! driven line by who drove, changing at the logged handover tick; the GIF
//! is the same bytes for any thread count; bad input (not a drive log, a
//! cut-off log, a window outside the log, bad rates) gets an error that
//! names it, or for a cut-off log, what is there and a warning.

use crate::cli_common;
use crate::synthetic_model;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use bayesteer::animate::{
    AnimateParams, CAR, DriveTrace, FrameRenderer, animate, frame_times, read_trace,
};
use bayesteer::drive::{DriveJob, StartPose, TickLog, drive_model};
use bayesteer::plot::{Canvas, Rgb};
use bayesteer_log::{CommandRecord, LogKind, LogMetadata, LogParams, LogWriter, TickRecord};
use bayesteer_supervisor::{SupervisorConfig, Trigger};
use synthetic_model::synthetic_bnn;

/// Ticks of trigger before the safety driver takes over.
const ON_TICKS: u32 = 250;

struct Drive {
    _dir: tempfile::TempDir,
    log: PathBuf,
    ticks: TickLog,
}

/// A drive of up to 3 s of the project track oakfield from 20 m/s whose
/// trigger holds from the first tick: the safety driver takes over after
/// `ON_TICKS` ticks.
fn drive() -> &'static Drive {
    static DRIVE: OnceLock<Drive> = OnceLock::new();
    DRIVE.get_or_init(|| {
        let dir = tempfile::tempdir().expect("tempdir");
        let out = dir.path().join("run");
        let job = DriveJob {
            track: "oakfield".into(),
            supervisor: SupervisorConfig {
                trigger: Trigger::Std { threshold: 0.0 },
                on_ticks: ON_TICKS,
                ..SupervisorConfig::default()
            },
            samples: 5,
            time_limit_s: Some(3.0),
            start: Some(StartPose {
                lateral_m: 0.0,
                heading_error_rad: 0.0,
                speed_mps: 20.0,
            }),
            out: Some(out.clone()),
            ..DriveJob::default()
        };
        let (model, meta) = synthetic_bnn(128, &[19, 8, 1]);
        let outcome = drive_model(&job, &model, &meta, &mut |_| {}).expect("drive");
        assert_eq!(
            outcome.report.handover_count, 1,
            "one takeover, no hand-back"
        );
        Drive {
            log: out.join("drive.mcap"),
            ticks: outcome.ticks,
            _dir: dir,
        }
    })
}

fn trace() -> &'static DriveTrace {
    static TRACE: OnceLock<DriveTrace> = OnceLock::new();
    TRACE.get_or_init(|| read_trace(&drive().log).expect("the drive log reads"))
}

fn renderer(trace: &DriveTrace) -> FrameRenderer<'_> {
    // The widest frames: the short drive spans the most pixels.
    FrameRenderer::new(trace, 4096, trace.span_s(), 10.0, String::new()).expect("renderer")
}

/// Centre of the pixels of exactly `colour`, and how many there are.
fn centroid(c: &Canvas, colour: Rgb) -> ((f64, f64), usize) {
    let w = c.width() as usize;
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
    for (k, p) in c.pixels().enumerate() {
        if p == colour {
            sx += (k % w) as f64 + 0.5;
            sy += (k / w) as f64 + 0.5;
            n += 1;
        }
    }
    ((sx / n.max(1) as f64, sy / n.max(1) as f64), n)
}

#[test]
fn the_log_is_read_as_the_drive_logged_it() {
    let (d, t) = (drive(), trace());
    assert_eq!(t.len(), d.ticks.len(), "every tick is logged");
    for k in [0, t.len() / 2, t.len() - 1] {
        assert_eq!(t.tick[k], d.ticks.tick[k]);
        assert!((t.x[k] - d.ticks.x[k]).abs() < 1e-9, "x at {k}");
        assert!((t.y[k] - d.ticks.y[k]).abs() < 1e-9, "y at {k}");
        assert!((t.steer[k] - d.ticks.steer[k]).abs() < 1e-9, "steer at {k}");
        assert_eq!(t.manual[k], d.ticks.manual[k], "mode at {k}");
        assert_eq!(t.ranges[k].len(), t.beam_angles_rad.len());
    }
    assert_eq!(t.track_name, "oakfield");
    assert!(t.truncation.is_none());
}

#[test]
fn the_car_is_drawn_where_the_log_puts_it() {
    let t = trace();
    let r = renderer(t);
    let (_, end) = t.span_s();
    let mut last: Option<(f64, f64)> = None;
    for time in [0.0, 0.25, 0.5, end] {
        let i = t.index_at(time);
        let frame = r.render(time);
        let ((cx, cy), n) = centroid(&frame, CAR);
        assert!(n > 30, "the car has {n} pixels at t = {time}");
        let (px, py) = r.pixel_of(t.x[i], t.y[i]);
        let off = (cx - f64::from(px)).hypot(cy - f64::from(py));
        assert!(
            off < 1.0,
            "t = {time}: car drawn at ({cx:.1}, {cy:.1}), logged pose at ({px:.1}, {py:.1})"
        );
        if let Some((lx, ly)) = last {
            assert!(
                (cx - lx).hypot(cy - ly) > 5.0,
                "the car moves between frames"
            );
        }
        last = Some((cx, cy));
    }
}

#[test]
fn the_line_changes_colour_at_the_logged_handover_tick() {
    let t = trace();
    assert_eq!(t.handovers.len(), 1);
    let h = &t.handovers[0];
    assert!(h.to_manual);
    let first_manual = t.manual.iter().position(|&m| m).expect("a manual tick");
    assert_eq!(
        t.tick[first_manual], h.tick,
        "manual from the logged handover tick"
    );
    let r = renderer(t);
    let (_, end) = t.span_s();
    let frame = r.render(end);
    let i_end = t.index_at(end);
    let px: Vec<(f32, f32)> = (0..t.len()).map(|k| r.pixel_of(t.x[k], t.y[k])).collect();
    let dist = |a: (f32, f32), b: (f32, f32)| (a.0 - b.0).hypot(a.1 - b.1);
    let (mut network, mut safety) = (0, 0);
    for k in (0..t.len()).step_by(10) {
        let p = px[k];
        let near_other = (0..t.len())
            .filter(|&j| (t.tick[j] >= h.tick) != (t.tick[k] >= h.tick))
            .any(|j| dist(px[j], p) < 5.0);
        if near_other || dist(px[i_end], p) < 16.0 {
            continue;
        }
        let got = frame.pixel(p.0 as u32, p.1 as u32).expect("inside");
        let want = if t.tick[k] >= h.tick {
            safety += 1;
            Rgb::SAFETY
        } else {
            network += 1;
            Rgb::NETWORK
        };
        assert_eq!(
            got, want,
            "tick {} (handover at tick {})",
            t.tick[k], h.tick
        );
    }
    assert!(
        network >= 3 && safety >= 3,
        "{network} and {safety} ticks checked"
    );
    // The statistics mark the handover once it is in their window.
    let right = |c: &Canvas| {
        let w = c.width() as usize;
        c.pixels()
            .enumerate()
            .filter(|(k, p)| k % w > (0.6 * w as f64) as usize && *p == Rgb::SAFETY)
            .count()
    };
    // (Before it, only the legend's swatch is in that colour.)
    let (before, after) = (
        right(&r.render(h.time_s - 0.05)),
        right(&r.render(h.time_s + 0.05)),
    );
    assert!(before < 50 && after > before + 200, "{before} -> {after}");
}

fn params() -> AnimateParams {
    AnimateParams {
        from_s: Some(0.5),
        to_s: Some(1.5),
        fps: 10.0,
        speedup: 2.0,
        width_px: 640,
        ..AnimateParams::default()
    }
}

/// The bytes of `params()`'s animation to a file of extension `ext`,
/// made on one thread and on two (six frames each).
fn on_one_and_two_threads(ext: &str) -> Vec<Vec<u8>> {
    let dir = tempfile::tempdir().unwrap();
    [1, 2]
        .map(|jobs| {
            let out = dir.path().join(format!("a{jobs}.{ext}"));
            let p = AnimateParams { jobs, ..params() };
            let s = animate(&drive().log, &out, &p, &mut |_| {}).expect("animate");
            assert_eq!(s.frames, frame_times((0.5, 1.5), 10.0, 2.0).len());
            assert_eq!(s.frames, 6);
            std::fs::read(&out).unwrap()
        })
        .to_vec()
}

#[test]
fn the_same_log_gives_the_same_gif_for_any_thread_count() {
    let bytes = on_one_and_two_threads("gif");
    assert_eq!(bytes[0], bytes[1]);
    assert!(bytes[0].starts_with(b"GIF89a"));
    // A GIF decoder reads every frame, at the asked size and delay.
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut dec = opts.read_info(bytes[0].as_slice()).expect("a GIF");
    let mut frames = 0;
    while let Some(f) = dec.read_next_frame().expect("a frame") {
        assert_eq!((f.width, f.delay), (640, 10));
        frames += 1;
    }
    assert_eq!(frames, 6);
}

#[test]
fn an_existing_gif_is_kept_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a.gif");
    std::fs::write(&out, b"mine").unwrap();
    let e = animate(&drive().log, &out, &params(), &mut |_| {}).unwrap_err();
    assert!(format!("{e:#}").contains("already exists"), "{e:#}");
    assert_eq!(std::fs::read(&out).unwrap(), b"mine");
    animate(
        &drive().log,
        &out,
        &AnimateParams {
            force: true,
            ..params()
        },
        &mut |_| {},
    )
    .expect("forced");
    assert!(std::fs::read(&out).unwrap().starts_with(b"GIF89a"));
}

fn error_of(log: &Path, p: &AnimateParams) -> String {
    let dir = tempfile::tempdir().unwrap();
    let e = animate(log, &dir.path().join("x.gif"), p, &mut |_| {}).unwrap_err();
    format!("{e:#}")
}

#[test]
fn rates_and_windows_out_of_range_are_named() {
    let log = &drive().log;
    for (p, needle) in [
        (
            AnimateParams {
                fps: 0.0,
                ..params()
            },
            "fps",
        ),
        (
            AnimateParams {
                fps: f64::NAN,
                ..params()
            },
            "fps",
        ),
        (
            AnimateParams {
                speedup: -1.0,
                ..params()
            },
            "speedup",
        ),
        (
            AnimateParams {
                speedup: f64::INFINITY,
                ..params()
            },
            "speedup",
        ),
        (
            AnimateParams {
                from_s: Some(30.0),
                to_s: None,
                ..params()
            },
            "--from 30 s is outside the log",
        ),
        (
            AnimateParams {
                to_s: Some(99.0),
                ..params()
            },
            "--to 99 s is outside the log",
        ),
    ] {
        let e = error_of(log, &p);
        assert!(e.contains(needle), "{needle}: {e}");
    }
}

#[test]
fn files_that_are_not_drive_logs_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let text = dir.path().join("notes.mcap");
    std::fs::write(&text, "not a log\n").unwrap();
    let e = error_of(&text, &params());
    assert!(
        e.contains("notes.mcap") && e.contains("not an MCAP file"),
        "{e}"
    );
    let dataset = dir.path().join("dataset.mcap");
    write_dataset(&dataset);
    let e = error_of(&dataset, &params());
    assert!(
        e.contains("is not a drive log") && e.contains("dataset"),
        "{e}"
    );
    let e = error_of(&dir.path().join("missing.mcap"), &params());
    assert!(e.contains("missing.mcap does not exist"), "{e}");
}

#[test]
fn a_cut_off_log_is_drawn_up_to_the_cut_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(&drive().log).unwrap();
    let cut = dir.path().join("drive.mcap.partial");
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let t = read_trace(&cut).expect("what is there");
    let trunc = t.truncation.as_ref().expect("the cut is reported");
    assert!(trunc.truncated);
    assert_eq!(trunc.samples, t.len());
    assert!(t.len() > 10 && t.len() < trace().len(), "{}", t.len());
    let out = dir.path().join("cut.gif");
    let s = animate(
        &cut,
        &out,
        &AnimateParams {
            from_s: None,
            to_s: None,
            ..params()
        },
        &mut |_| {},
    )
    .expect("animate what is there");
    assert!(s.truncation.is_some());
    assert!(s.window_s.1 < trace().span_s().1);
    // The CLI names the cut on stderr.
    let out2 = dir.path().join("cli.gif");
    let o = cli_common::bin()
        .args([
            "animate",
            cut.to_str().unwrap(),
            "--out",
            out2.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("truncated"), "{err}");
    assert!(out2.exists());
}

#[test]
fn the_command_refuses_bad_input_without_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let log = drive().log.to_str().unwrap().to_string();
    let out = dir.path().join("a.gif");
    let out = out.to_str().unwrap();
    cli_common::fails(
        &["animate", &log, "--out", out, "--fps", "0"],
        &["invalid fps"],
    );
    cli_common::fails(
        &["animate", &log, "--out", out, "--speedup", "nan"],
        &["invalid speedup"],
    );
    cli_common::fails(
        &["animate", &log, "--out", out, "--from", "1000"],
        &["--from 1000 s is outside the log"],
    );
    let avi = dir.path().join("a.avi");
    cli_common::fails(
        &["animate", &log, "--out", avi.to_str().unwrap()],
        &[".gif or .mp4"],
    );
    let text = cli_common::ok(&[
        "animate", &log, "--out", out, "--from", "1", "--to", "2", "--width", "640",
    ]);
    assert!(
        text.contains("wrote") && text.contains("11 frames"),
        "{text}"
    );
    cli_common::fails(&["animate", &log, "--out", out], &["already exists"]);
    // Progress: a line per stage on a stderr that is no terminal (here a
    // pipe), nothing with -q; stdout the same either way.
    let run = |quiet: bool| {
        let mut c = cli_common::bin();
        c.args([
            "animate", &log, "--out", out, "--from", "1", "--to", "1.5", "--force",
        ]);
        if quiet {
            c.arg("-q");
        }
        let o = c.output().unwrap();
        assert!(o.status.success());
        (
            String::from_utf8_lossy(&o.stdout).into_owned(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (loud_out, loud_err) = run(false);
    let (quiet_out, quiet_err) = run(true);
    assert!(
        loud_err.contains("animate: reading") && loud_err.contains("animate: drawing 6 frames"),
        "{loud_err}"
    );
    assert_eq!(quiet_err, "");
    let words = |s: &str| s.split(" in ").next().unwrap_or("").to_string();
    assert_eq!(words(&loud_out), words(&quiet_out));
}

/// A two-tick dataset log, as `bayesteer collect` writes them.
fn write_dataset(path: &Path) {
    let meta = LogMetadata {
        kind: LogKind::Dataset,
        sensor: serde_json::json!({}),
        car: serde_json::json!({}),
        track: "oakfield".into(),
        seed: 0,
        program_version: "test".into(),
        extra: Default::default(),
    };
    let mut w = LogWriter::create(path, &meta, false, &LogParams::default()).unwrap();
    let command = CommandRecord::default();
    for k in 0..2u64 {
        w.write_tick(&TickRecord {
            time_ns: k * 2_000_000,
            x: 0.0,
            y: 0.0,
            yaw: 0.0,
            beam_angles: &[0.0],
            ranges: &[10.0],
            command: &command,
        })
        .unwrap();
    }
    w.finish().unwrap();
}

/// Built with the `mp4` feature: the drive as an H.264 MP4, one sample per
/// frame at the asked rate, the same bytes for any thread count, and its
/// decoded frames the rendered ones (up to the codec's loss).
#[cfg(feature = "mp4")]
#[test]
fn an_mp4_holds_the_frames_a_decoder_gives_back() {
    use openh264::formats::YUVSource;

    let bytes = on_one_and_two_threads("mp4");
    assert_eq!(bytes[0], bytes[1], "the thread count changed the file");
    let size = bytes[0].len() as u64;
    let mut reader = mp4::Mp4Reader::read_header(std::io::Cursor::new(&bytes[0]), size).unwrap();
    let (&id, track) = reader.tracks().iter().next().expect("a track");
    assert_eq!(reader.tracks().len(), 1);
    assert_eq!(track.sample_count(), 6);
    // 10 fps: every frame a tenth of a second of the track's clock
    assert_eq!(track.timescale(), 10_000);
    let (w, h) = (track.width() as usize, track.height() as usize);
    let mut stream = Vec::new();
    for nal in [
        track.sequence_parameter_set().unwrap(),
        track.picture_parameter_set().unwrap(),
    ] {
        stream.extend_from_slice(&[0, 0, 0, 1]);
        stream.extend_from_slice(nal);
    }
    let sample = reader
        .read_sample(id, 1)
        .unwrap()
        .expect("the first sample");
    assert_eq!(sample.duration, 1000);
    assert!(sample.is_sync, "the first frame is a key frame");
    let mut rest = &sample.bytes[..];
    while rest.len() >= 4 {
        let n = u32::from_be_bytes([rest[0], rest[1], rest[2], rest[3]]) as usize;
        stream.extend_from_slice(&[0, 0, 0, 1]);
        stream.extend_from_slice(&rest[4..4 + n]);
        rest = &rest[4 + n..];
    }
    let mut decoder = openh264::decoder::Decoder::new().unwrap();
    let yuv = decoder.decode(&stream).unwrap().expect("a decoded frame");
    assert_eq!(yuv.dimensions(), (w, h));
    let mut rgb = vec![0u8; w * h * 3];
    yuv.write_rgb8(&mut rgb);
    // the first frame as animate drew it
    let p = params();
    let trace = trace();
    let caption = format!("{}  {}x speed  {} fps", trace.track_name, p.speedup, p.fps);
    let frame = FrameRenderer::new(trace, p.width_px, (0.5, 1.5), p.history_s, caption)
        .unwrap()
        .render(0.5);
    let cw = frame.width() as usize;
    assert!(w >= cw && w - cw <= 1, "{w} px for a frame of {cw}");
    let (mut err, mut n) = (0.0, 0.0);
    for (k, px) in frame.pixels().enumerate() {
        let (x, y) = (k % cw, k / cw);
        let q = 3 * (y * w + x);
        for (a, b) in [px.0, px.1, px.2].into_iter().zip(&rgb[q..q + 3]) {
            err += (f64::from(a) - f64::from(*b)).abs();
            n += 1.0;
        }
    }
    assert!(err / n < 8.0, "mean error {} per channel", err / n);
}

/// Without the `mp4` feature an .mp4 is refused, saying how to get one.
#[cfg(not(feature = "mp4"))]
#[test]
fn an_mp4_without_the_feature_says_how_to_build_one() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a.mp4");
    let e = animate(&drive().log, &out, &params(), &mut |_| {}).unwrap_err();
    assert!(format!("{e:#}").contains("`mp4` feature"), "{e:#}");
    assert!(!out.exists());
}
