//! `bayesteer.Track`: loading project, TORCS and file tracks, their summary
//! as a dict, and their stations and boundary polylines as numpy arrays;
//! `bayesteer.list_tracks()`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use bayesteer_sim::track::catalog::{self, TrackKind};
use bayesteer_sim::track::info::TrackInfo;
use bayesteer_sim::track::{Boundary, Station};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyFileNotFoundError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{OrPyErr, type_error};
use crate::json;

/// A built race track (immutable; shared by the worlds driving on it).
#[pyclass(name = "Track", module = "bayesteer._core", frozen)]
pub struct PyTrack {
    /// The Rust track.
    pub inner: Arc<bayesteer_sim::Track>,
}

/// A track argument: a `Track`, or a name / path to load.
pub fn track_arg(obj: &Bound<'_, PyAny>) -> PyResult<Arc<bayesteer_sim::Track>> {
    if let Ok(t) = obj.cast::<PyTrack>() {
        return Ok(t.get().inner.clone());
    }
    let name = name_or_path(obj, "track")?;
    load(obj.py(), &name)
}

/// The text of a `str` or `os.PathLike` argument.
pub fn name_or_path(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<String> {
    if let Ok(s) = obj.extract::<String>() {
        return Ok(s);
    }
    if let Ok(p) = obj.extract::<PathBuf>() {
        return Ok(p.to_string_lossy().into_owned());
    }
    Err(type_error(
        what,
        "a Track, a track name or a path (str or os.PathLike)",
        obj,
    ))
}

/// Loads `name` with the GIL released; a missing file is `FileNotFoundError`.
fn load(py: Python<'_>, name: &str) -> PyResult<Arc<bayesteer_sim::Track>> {
    let path = Path::new(name.trim());
    let looks_like_file = path.extension().is_some() && !name.trim().starts_with("torcs:");
    if looks_like_file && !path.exists() {
        return Err(PyFileNotFoundError::new_err((
            2,
            "No such track file".to_string(),
            path.display().to_string(),
        )));
    }
    let owned = name.to_string();
    let track = py.detach(move || catalog::load_track(&owned)).py()?;
    Ok(Arc::new(track))
}

#[pymethods]
impl PyTrack {
    /// Loads a project track (`"oakfield"`), a TORCS track (`"torcs:forza"`,
    /// `"torcs:road/forza"`) or a `.toml` / `.xml` file.
    #[staticmethod]
    fn load(name_or_path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let name = name_or_path_str(name_or_path)?;
        Ok(PyTrack {
            inner: load(name_or_path.py(), &name)?,
        })
    }

    /// Display name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// Centreline length, m.
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length()
    }

    /// Main track width, m.
    #[getter]
    fn width(&self) -> f64 {
        self.inner.width()
    }

    /// Whether the track is a loop.
    #[getter]
    fn closed(&self) -> bool {
        self.inner.is_closed()
    }

    /// Friction coefficient of the main surface.
    #[getter]
    fn friction(&self) -> f64 {
        self.inner.friction()
    }

    /// The summary figures (`bayesteer tracks info`) as a dict.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let track = self.inner.clone();
        let info = py.detach(move || TrackInfo::of(&track));
        json::to_py(py, &info)
    }

    /// The stations as a dict of float64 arrays of equal length: `s`, `x`,
    /// `y`, `heading`, `curvature`, `left_edge`, `right_edge`, `left_wall`,
    /// `right_wall` (distances from the centreline, m, all positive).
    fn stations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let st = self.inner.stations();
        let col = |f: fn(&Station) -> f64| -> Bound<'py, PyArray1<f64>> {
            st.iter().map(f).collect::<Vec<f64>>().into_pyarray(py)
        };
        let d = PyDict::new(py);
        d.set_item("s", col(|s| s.s))?;
        d.set_item("x", col(|s| s.x))?;
        d.set_item("y", col(|s| s.y))?;
        d.set_item("heading", col(|s| s.heading))?;
        d.set_item("curvature", col(|s| s.curvature))?;
        d.set_item("left_edge", col(|s| s.left_edge))?;
        d.set_item("right_edge", col(|s| s.right_edge))?;
        d.set_item("left_wall", col(|s| s.left_wall))?;
        d.set_item("right_wall", col(|s| s.right_wall))?;
        Ok(d)
    }

    /// The four boundaries as `(N, 2)` float64 polylines of x, y in m, one
    /// point per station: `left_edge`, `right_edge`, `left_wall`, `right_wall`.
    fn edges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let st = self.inner.stations();
        let d = PyDict::new(py);
        for (key, b) in [
            ("left_edge", Boundary::LeftEdge),
            ("right_edge", Boundary::RightEdge),
            ("left_wall", Boundary::LeftWall),
            ("right_wall", Boundary::RightWall),
        ] {
            d.set_item(key, polyline(py, st, b))?;
        }
        Ok(d)
    }

    /// The centreline pose `(x, y, heading)` at arc length `s` (m; wrapped
    /// on a loop, clamped on an open track).
    fn pose_at(&self, s: f64) -> (f64, f64, f64) {
        let p = self.inner.pose_at(if s.is_finite() { s } else { 0.0 });
        (p.x, p.y, p.heading)
    }

    fn __repr__(&self) -> String {
        format!(
            "Track(name={:?}, length={:.1} m, width={:.1} m, closed={})",
            self.inner.name(),
            self.inner.length(),
            self.inner.width(),
            self.inner.is_closed()
        )
    }
}

fn name_or_path_str(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    name_or_path(obj, "name_or_path")
}

/// One boundary as an `(N, 2)` array.
fn polyline<'py>(py: Python<'py>, st: &[Station], b: Boundary) -> Bound<'py, PyArray2<f64>> {
    let mut flat = Vec::with_capacity(2 * st.len());
    for s in st {
        let (x, y) = s.offset_point(b.offset(s));
        flat.push(x);
        flat.push(y);
    }
    match Array2::from_shape_vec((st.len(), 2), flat) {
        Ok(a) => a.into_pyarray(py),
        Err(_) => PyArray2::zeros(py, [0, 2], false),
    }
}

/// Every track `Track.load` accepts by name: a list of dicts with `name`,
/// `kind` (`"project"` or `"torcs"`) and `path` (the TORCS XML file or None).
#[pyfunction]
pub fn list_tracks(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let entries = py.detach(catalog::list);
    entries
        .into_iter()
        .map(|e| {
            let d = PyDict::new(py);
            d.set_item("name", e.name)?;
            d.set_item(
                "kind",
                match e.kind {
                    TrackKind::Project => "project",
                    TrackKind::Torcs => "torcs",
                },
            )?;
            d.set_item("path", e.path.map(|p| p.to_string_lossy().into_owned()))?;
            Ok(d)
        })
        .collect()
}
