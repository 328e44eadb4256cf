//! The info figures of a track: the JSON has exactly its keys, and the
//! figures are the track's.

use bayesteer_sim::track::{catalog, info::TrackInfo};

#[test]
fn info_json_has_exactly_its_keys() {
    let t = catalog::load_track("oakfield").unwrap();
    let info = TrackInfo::of(&t);
    let v = serde_json::to_value(&info).unwrap();
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "closure_gap_m",
            "closure_heading_deg",
            "length_m",
            "min_radius_m",
            "name",
            "self_crossing",
            "subsegments",
            "width_m"
        ]
    );
    assert_eq!(info.name, "oakfield");
    assert!((info.min_radius_m.unwrap() - 45.0).abs() < 1e-9);
    assert_eq!(info.width_m, 12.0);
    let back: TrackInfo = serde_json::from_value(v).unwrap();
    assert_eq!(back, info);
}
