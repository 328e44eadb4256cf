"""Tracks from Python: loading by name and path, info, stations, edges."""

import math
import os
from pathlib import Path

import numpy as np
import pytest

import bayesteer

REPO = Path(__file__).resolve().parents[1]


def test_list_tracks_starts_with_the_project_tracks() -> None:
    tracks = bayesteer.list_tracks()
    names = [t["name"] for t in tracks]
    assert "oakfield" in names
    project = [t for t in tracks if t["kind"] == "project"]
    assert project and all(t["path"] is None for t in project)
    assert {t["kind"] for t in tracks} <= {"project", "torcs"}


def test_every_listed_project_track_loads() -> None:
    for entry in bayesteer.list_tracks():
        if entry["kind"] == "project":
            track = bayesteer.Track.load(entry["name"])
            assert track.name == entry["name"]
            assert track.length > 100.0


def test_loading_by_path_matches_loading_by_name() -> None:
    by_name = bayesteer.Track.load("oakfield")
    by_path = bayesteer.Track.load(REPO / "tracks" / "oakfield.toml")
    assert by_path.length == pytest.approx(by_name.length, abs=1e-9)
    assert by_path.width == by_name.width


def test_info_is_a_dict_of_the_summary_figures() -> None:
    track = bayesteer.Track.load("oakfield")
    info = track.info()
    assert info["name"] == "oakfield"
    assert info["length_m"] == pytest.approx(track.length)
    assert info["width_m"] == track.width
    assert isinstance(info["self_crossing"], bool)
    assert info["subsegments"] >= 1


def test_stations_are_numpy_columns_of_equal_length_and_consistent() -> None:
    track = bayesteer.Track.load("oakfield")
    st = track.stations()
    n = len(st["s"])
    for key in ["x", "y", "heading", "curvature", "left_edge", "right_edge",
                "left_wall", "right_wall"]:
        assert st[key].dtype == np.float64
        assert st[key].shape == (n,)
    assert st["s"][0] == 0.0
    assert st["s"][-1] == pytest.approx(track.length)
    assert np.all(np.diff(st["s"]) > 0) and np.all(np.diff(st["s"]) <= 1.0 + 1e-9)
    # Consecutive stations are about ds apart in the plane.
    step = np.hypot(np.diff(st["x"]), np.diff(st["y"]))
    assert np.all(step <= np.diff(st["s"]) + 1e-6)
    assert np.allclose(st["left_edge"] + st["right_edge"], track.width)
    assert np.all(st["left_wall"] >= st["left_edge"])


def test_edges_are_offset_from_the_centreline_by_the_station_widths() -> None:
    track = bayesteer.Track.load("oakfield")
    st = track.stations()
    edges = track.edges()
    for key, sign in [("left_edge", 1.0), ("right_edge", -1.0),
                      ("left_wall", 1.0), ("right_wall", -1.0)]:
        poly = edges[key]
        assert poly.shape == (len(st["s"]), 2)
        dist = np.hypot(poly[:, 0] - st["x"], poly[:, 1] - st["y"])
        assert np.allclose(dist, st[key])
        # The left side is to the left of the driving direction.
        nx, ny = -np.sin(st["heading"]), np.cos(st["heading"])
        side = (poly[:, 0] - st["x"]) * nx + (poly[:, 1] - st["y"]) * ny
        assert np.all(sign * side >= -1e-9)


def test_pose_at_is_on_the_stations() -> None:
    track = bayesteer.Track.load("oakfield")
    st = track.stations()
    i = len(st["s"]) // 3
    x, y, h = track.pose_at(float(st["s"][i]))
    assert (x, y) == pytest.approx((st["x"][i], st["y"][i]), abs=1e-6)
    assert math.cos(h - st["heading"][i]) == pytest.approx(1.0)


def _torcs_tracks() -> list[str]:
    return [t["name"] for t in bayesteer.list_tracks() if t["kind"] == "torcs"]


def test_torcs_track_by_name_when_installed() -> None:
    names = _torcs_tracks()
    if not names:
        if os.environ.get("BAYESTEER_REQUIRE_TORCS") == "1":
            pytest.fail("no TORCS tracks found and BAYESTEER_REQUIRE_TORCS=1")
        pytest.skip("no TORCS data installed")
    track = bayesteer.Track.load(names[0])
    assert track.name.startswith("torcs:")
    assert len(track.edges()["left_edge"]) > 10
