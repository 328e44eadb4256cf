//! The TORCS 1.3 track importer: XML (version 3 and 4 files) to a
//! [`TrackSpec`], and finding installed TORCS tracks.
//!
//! A TORCS track is named `torcs:forza` (searched in every category),
//! `torcs:road/forza`, or by a path to its XML file. The data folder is
//! `BAYESTEER_TORCS_DIR`, else `/usr/share/games/torcs` (Debian's
//! `torcs-data`), else `/usr/local/share/games/torcs`, else the repository's
//! `tracks/torcs/` ([`BUNDLED_TORCS_DIR`]: the five tracks of the paper,
//! found by a binary built from the source tree); tracks live in
//! `<dir>/tracks/<category>/<name>/<name>.xml`.
//!
//! Loading goes: [`entities`] (external entities spliced in, undeclared or
//! missing ones dropped) → [`params`] (the section tree, units, first
//! duplicate wins) → [`v4`] or [`v3`] (segments and side strips) →
//! [`surfaces`] (friction of the main surface).
//!
//! Choices where TORCS is lenient: a missing Main Track "width" is 15 m as
//! in TORCS (a zero, negative or non-numeric one is an error); a missing or
//! non-positive `lg`, `radius` or `arc` is an error naming the segment (TORCS
//! would build a degenerate segment); negative strip widths mean no strip,
//! as in TORCS. Units are gfParm's whole table ([`units`]). A value that is
//! not a number, a unit not in that table, or an element gfParm does not
//! know is an error naming the section and attribute when the section is one
//! the geometry reads ("Header", "Main Track", "Surfaces" and the main
//! surface's own section), and a warning anywhere else ("Local Info",
//! "Graphic", cameras, ...), as TORCS loads such files.

pub mod entities;
pub mod params;
mod shape;
pub mod surfaces;
pub mod units;
pub mod v3;
pub mod v4;

use std::path::{Path, PathBuf};

use crate::error::{Result, SimError};
use crate::track::TrackSpec;

/// Environment variable naming the TORCS data folder.
pub const TORCS_DIR_ENV: &str = "BAYESTEER_TORCS_DIR";
/// Folders searched for TORCS data when [`TORCS_DIR_ENV`] is unset, in order.
pub const DEFAULT_TORCS_DIRS: [&str; 2] =
    ["/usr/share/games/torcs", "/usr/local/share/games/torcs"];

/// The repository's copy of the paper's five TORCS tracks (`tracks/torcs/`,
/// laid out as a TORCS data folder), searched after [`DEFAULT_TORCS_DIRS`].
/// The path is the source tree's, fixed at build time: a binary moved away
/// from its source tree does not find it.
pub const BUNDLED_TORCS_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tracks/torcs");

/// One installed TORCS track.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TorcsEntry {
    /// Category folder, e.g. `road` or `oval`.
    pub category: String,
    /// Track folder name, e.g. `forza`.
    pub name: String,
    /// The track's XML file.
    pub path: PathBuf,
}

impl TorcsEntry {
    /// The track's full name, `torcs:<category>/<name>`.
    pub fn full_name(&self) -> String {
        format!("torcs:{}/{}", self.category, self.name)
    }
}

/// The TORCS data folder: `BAYESTEER_TORCS_DIR` if set and non-empty (even
/// when it does not exist, so that a wrong setting is reported rather than
/// silently replaced), else the first existing default folder, else the
/// repository's [`BUNDLED_TORCS_DIR`] when it exists.
pub fn data_dir() -> Option<PathBuf> {
    if let Some(v) = std::env::var_os(TORCS_DIR_ENV)
        && !v.is_empty()
    {
        return Some(PathBuf::from(v));
    }
    DEFAULT_TORCS_DIRS
        .iter()
        .chain(std::iter::once(&BUNDLED_TORCS_DIR))
        .map(PathBuf::from)
        .find(|p| p.join("tracks").is_dir())
}

/// Every track under `<data_dir>/tracks/<category>/<name>/<name>.xml`,
/// sorted by category then name; empty when no data folder is found.
pub fn installed() -> Vec<TorcsEntry> {
    data_dir().map(|d| installed_in(&d)).unwrap_or_default()
}

/// The tracks installed under the data folder `dir`, sorted.
pub fn installed_in(dir: &Path) -> Vec<TorcsEntry> {
    let mut out = Vec::new();
    for cat in sorted_dirs(&dir.join("tracks")) {
        let Some(category) = file_name(&cat) else {
            continue;
        };
        for track in sorted_dirs(&cat) {
            let Some(name) = file_name(&track) else {
                continue;
            };
            let path = track.join(format!("{name}.xml"));
            if path.is_file() {
                out.push(TorcsEntry {
                    category: category.clone(),
                    name,
                    path,
                });
            }
        }
    }
    out
}

/// Resolves a TORCS track name (without the `torcs:` prefix): `forza`
/// (searched in every category) or `road/forza`, to its XML file.
pub fn resolve(name: &str) -> Result<PathBuf> {
    let Some(dir) = data_dir() else {
        return Err(SimError::TrackNotFound {
            name: format!("torcs:{name}"),
            hint: format!(
                "no TORCS data folder: set {TORCS_DIR_ENV}, or install Debian's torcs-data \
                 (looked in {})",
                DEFAULT_TORCS_DIRS.join(", ")
            ),
        });
    };
    resolve_in(&dir, name)
}

/// [`resolve`] against the data folder `dir`.
pub fn resolve_in(dir: &Path, name: &str) -> Result<PathBuf> {
    let not_found = |hint: String| SimError::TrackNotFound {
        name: format!("torcs:{name}"),
        hint,
    };
    let valid = |p: &str| !p.is_empty() && p != "." && p != ".." && !p.contains('\\');
    match name.split_once('/') {
        Some((cat, track)) => {
            if !valid(cat) || !valid(track) || track.contains('/') {
                return Err(not_found(
                    "a TORCS track name is NAME or CATEGORY/NAME".into(),
                ));
            }
            let path = dir
                .join("tracks")
                .join(cat)
                .join(track)
                .join(format!("{track}.xml"));
            if path.is_file() {
                Ok(path)
            } else {
                Err(not_found(format!("no file {}", path.display())))
            }
        }
        None => {
            if !valid(name) {
                return Err(not_found(
                    "a TORCS track name is NAME or CATEGORY/NAME".into(),
                ));
            }
            let all = installed_in(dir);
            let hits: Vec<&TorcsEntry> = all.iter().filter(|e| e.name == name).collect();
            match hits.as_slice() {
                [one] => Ok(one.path.clone()),
                [] => Err(not_found(format!(
                    "looked in {}/tracks/*/{name}/{name}.xml ({} TORCS tracks installed)",
                    dir.display(),
                    all.len()
                ))),
                many => Err(SimError::track(
                    format!("torcs:{name}"),
                    format!(
                        "ambiguous TORCS track name, matches {}; name one as CATEGORY/NAME",
                        many.iter()
                            .map(|e| e.full_name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )),
            }
        }
    }
}

/// A loaded TORCS track and what in its file was passed over.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    /// The track.
    pub spec: TrackSpec,
    /// One line per attribute or element left out of a section the geometry
    /// does not use, naming the file, section and attribute.
    pub warnings: Vec<String>,
}

/// Loads a TORCS track XML file (see [`load_with_warnings`]), dropping the
/// warnings.
pub fn load(path: &Path) -> Result<TrackSpec> {
    load_with_warnings(path).map(|l| l.spec)
}

/// Loads a TORCS track XML file. The spec is named `torcs:<category>/<name>`
/// when the file sits in a TORCS layout (`.../tracks/<category>/<name>/<name>.xml`),
/// else after the file stem; TORCS tracks are loops (`closed: true`).
pub fn load_with_warnings(path: &Path) -> Result<Loaded> {
    let origin = path.display().to_string();
    let text = read_text(path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let xml = entities::resolve(&text, dir, &origin)?;
    let tree = params::Params::parse(&xml, &origin)?;
    let Some(main) = tree.section("Main Track") else {
        return Err(SimError::track(
            &origin,
            "not a TORCS track: no \"Main Track\" section",
        ));
    };
    let surface = main.str("surface").unwrap_or("").to_string();
    let warnings = tree.check(&origin, |section| used_by_geometry(section, &surface))?;
    let geom = read_geometry(&tree, main, &origin)?;
    let friction = surfaces::main_friction(&tree, main, data_dir().as_deref(), &origin)?;
    let spec = TrackSpec {
        name: track_name(path),
        origin,
        width: geom.width,
        closed: true,
        friction,
        segments: geom.segments,
    };
    Ok(Loaded { spec, warnings })
}

/// Whether the geometry reads the section at `path`: "Header" (the
/// version), "Main Track" and everything under it, "Surfaces" and the
/// top-level section named after the main `surface`.
fn used_by_geometry(path: &str, surface: &str) -> bool {
    let top = path.split('/').next().unwrap_or("");
    matches!(top, "Header" | "Main Track" | "Surfaces") || (!surface.is_empty() && top == surface)
}

/// Reads the segments as a version 3 or 4 file, as "Header/version" says;
/// a file without a version is read by the layout of its segment list.
fn read_geometry(tree: &params::Params, main: &params::Section, origin: &str) -> Result<Geometry> {
    match tree.num("Header", "version") {
        Some(4.0) => v4::read(main, origin),
        Some(3.0) => v3::read(main, origin),
        _ if main.child("Track Segments").is_some() => v4::read(main, origin),
        _ if main.child("segments").is_some() => v3::read(main, origin),
        version => Err(SimError::track(
            origin,
            format!(
                "not a TORCS track: \"Main Track\" has neither \"Track Segments\" (version 4) \
                 nor \"segments\" (version 3){}",
                version.map_or(String::new(), |v| format!("; Header/version is {v}"))
            ),
        )),
    }
}

/// What [`v3::read`] and [`v4::read`] produce.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Main track width, m.
    pub width: f64,
    /// The segments in driving order.
    pub segments: Vec<crate::track::Segment>,
}

/// `torcs:<category>/<name>` for a file at `.../tracks/<category>/<name>/<name>.xml`,
/// else the file stem.
fn track_name(path: &Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    let parent = path.parent();
    let track_dir = parent.and_then(file_name);
    let category = parent.and_then(Path::parent).and_then(file_name);
    let tracks = parent
        .and_then(Path::parent)
        .and_then(Path::parent)
        .and_then(file_name);
    match (track_dir, category, tracks) {
        (Some(t), Some(c), Some(root)) if t == stem && root == "tracks" => {
            format!("torcs:{c}/{t}")
        }
        _ => stem,
    }
}

/// A file's text: UTF-8, or else Latin-1 (some TORCS files are).
fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|source| SimError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(match String::from_utf8(bytes) {
        Ok(s) => s,
        Err(e) => e.into_bytes().into_iter().map(char::from).collect(),
    })
}

fn file_name(p: &Path) -> Option<String> {
    p.file_name().map(|s| s.to_string_lossy().into_owned())
}

fn sorted_dirs(dir: &Path) -> Vec<PathBuf> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = rd
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    v.sort();
    v
}
