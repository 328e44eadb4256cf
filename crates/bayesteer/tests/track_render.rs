//! The PNG map of a track: images fit the requested size, show asphalt,
//! edges, the yellow start arrow and the scale bar; bad render settings are
//! refused.

use bayesteer::figures::track_render as render;
use bayesteer_sim::track::catalog;

fn decode(bytes: &[u8]) -> tiny_skia::Pixmap {
    tiny_skia::Pixmap::decode_png(bytes).unwrap()
}

fn count(pm: &tiny_skia::Pixmap, f: impl Fn(u8, u8, u8) -> bool) -> usize {
    pm.pixels()
        .iter()
        .filter(|p| f(p.red(), p.green(), p.blue()))
        .count()
}

#[test]
fn every_project_track_renders_to_a_recognisable_map() {
    for name in ["oakfield", "longmere", "kestrel-ridge", "adder-pass"] {
        let t = catalog::load_track(name).unwrap();
        let p = render::RenderParams {
            max_size_px: 800,
            ..Default::default()
        };
        let pm = decode(&render::render_png_bytes(&t, &p).unwrap());
        assert!(pm.width().max(pm.height()) <= 800 + 48, "{name}");
        assert!(pm.width().max(pm.height()) >= 790, "{name}");
        // Asphalt (80, 84, 88): about length * width * scale^2 pixels.
        let asphalt = count(&pm, |r, g, b| (r, g, b) == (80, 84, 88));
        assert!(asphalt > 2000, "{name}: {asphalt}");
        let white = count(&pm, |r, g, b| r > 250 && g > 250 && b > 250);
        assert!(white > 500, "{name}: {white}");
        // The yellow arrow and the black scale bar.
        let yellow = count(&pm, |r, g, b| r > 240 && (190..=210).contains(&g) && b < 40);
        assert!(yellow > 50, "{name}: {yellow}");
        let black = count(&pm, |r, g, b| r < 10 && g < 10 && b < 10);
        assert!(black > 200, "{name}: {black}");
    }
}

#[test]
fn render_png_writes_a_file_and_bad_settings_are_refused() {
    let t = catalog::load_track("adder-pass").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map.png");
    render::render_png(&t, &out, &Default::default()).unwrap();
    let pm = decode(&std::fs::read(&out).unwrap());
    assert_eq!(pm.width().max(pm.height() - 48), 1600);
    for p in [
        render::RenderParams {
            max_size_px: 10,
            ..Default::default()
        },
        render::RenderParams {
            margin_px: -1.0,
            ..Default::default()
        },
        render::RenderParams {
            line_px: f32::NAN,
            ..Default::default()
        },
    ] {
        let e = render::render_png_bytes(&t, &p).unwrap_err().to_string();
        assert!(e.contains("RenderParams."), "{e}");
    }
    let e = render::render_png(
        &t,
        &dir.path().join("no/such/dir/map.png"),
        &Default::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("no/such/dir/map.png"), "{e}");
}
