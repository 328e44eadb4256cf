//! The tracks a model saw: read from its datasets' metadata (one name per
//! track and variant, e.g. `torcs:road/forza [width x1.4]`), as `train`
//! and `dagger` store them in the model file's `train_tracks`, and the real
//! tracks behind those names, which a study must not test on and a failure
//! predictor rolls out on by default.

use bayesteer_log::LogMetadata;
use bayesteer_sim::track::TrackVariant;

/// The metadata key under which `collect` lists the tracks of a dataset
/// that covers more than one (track or variant).
pub const TRACKS_KEY: &str = "tracks";

/// The tracks of one dataset: its `tracks` list when it covers several,
/// else its one `track`.
pub fn dataset_tracks(meta: &LogMetadata) -> Vec<String> {
    meta.extra
        .get(TRACKS_KEY)
        .and_then(|s| serde_json::from_str::<Vec<String>>(s).ok())
        .filter(|v| !v.is_empty())
        .unwrap_or_else(|| vec![meta.track.clone()])
}

/// Adds the tracks of `meta` to `seen`, each once, in order.
pub fn add_dataset_tracks(seen: &mut Vec<String>, meta: &LogMetadata) {
    for t in dataset_tracks(meta) {
        if !seen.contains(&t) {
            seen.push(t);
        }
    }
}

/// The real tracks behind a model's `train_tracks`: each name without its
/// variant suffix, each once, in order. A name written by an older version
/// for a dataset of several tracks (`a, b [width x1.4, mirrored]`) is split
/// at the commas outside the brackets, so no training track goes unseen.
pub fn base_tracks(train_tracks: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for joined in train_tracks {
        for name in split_outside_brackets(joined) {
            let base = TrackVariant::base_name(name).trim().to_string();
            if !base.is_empty() && !out.contains(&base) {
                out.push(base);
            }
        }
    }
    out
}

/// `s` split at every `", "` that is not inside `[...]`.
fn split_outside_brackets(s: &str) -> Vec<&str> {
    let mut parts = Vec::new();
    let mut depth = 0usize;
    let mut start = 0;
    let bytes = s.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'[' => depth += 1,
            b']' => depth = depth.saturating_sub(1),
            b',' if depth == 0 && bytes.get(i + 1) == Some(&b' ') => {
                parts.push(&s[start..i]);
                start = i + 2;
                i += 1;
            }
            _ => {}
        }
        i += 1;
    }
    parts.push(&s[start..]);
    parts
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    fn meta(track: &str, tracks: Option<&[&str]>) -> LogMetadata {
        let mut extra = BTreeMap::new();
        if let Some(t) = tracks {
            extra.insert(TRACKS_KEY.into(), serde_json::to_string(t).unwrap());
        }
        LogMetadata {
            kind: bayesteer_log::LogKind::Dataset,
            sensor: serde_json::Value::Null,
            car: serde_json::Value::Null,
            track: track.into(),
            seed: 0,
            program_version: String::new(),
            extra,
        }
    }

    #[test]
    fn a_dataset_of_several_tracks_lists_each() {
        let names = [
            "torcs:road/forza",
            "torcs:road/forza [width x1.4, mirrored]",
            "torcs:oval/c-speedway",
        ];
        let m = meta(&names.join(", "), Some(&names));
        assert_eq!(dataset_tracks(&m), names);
        let mut seen = vec!["torcs:road/forza".to_string()];
        add_dataset_tracks(&mut seen, &m);
        assert_eq!(seen, names);
        assert_eq!(dataset_tracks(&meta("oakfield", None)), ["oakfield"]);
    }

    #[test]
    fn the_base_tracks_drop_variants_and_split_old_joined_names() {
        let stored = vec![
            "torcs:road/forza [width x0.8]".to_string(),
            "torcs:road/forza, torcs:road/forza [width x1.4, mirrored], oakfield".to_string(),
            "oakfield [mirrored]".to_string(),
        ];
        assert_eq!(base_tracks(&stored), ["torcs:road/forza", "oakfield"]);
        assert!(base_tracks(&[]).is_empty());
    }
}
