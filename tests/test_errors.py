"""The exception hierarchy: one root, a class per kind, OS errors as Python's."""

import pytest

import bayesteer

KINDS = [
    bayesteer.TrackError,
    bayesteer.ConfigError,
    bayesteer.SimulationError,
    bayesteer.DatasetError,
    bayesteer.ModelError,
    bayesteer.SupervisorError,
]


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_derives_from_the_root(kind: type[Exception]) -> None:
    assert issubclass(kind, bayesteer.BayesteerError)
    assert kind is not bayesteer.BayesteerError
    assert kind.__module__ == "bayesteer"


def test_root_is_an_exception_but_not_a_value_error() -> None:
    assert issubclass(bayesteer.BayesteerError, Exception)
    assert not issubclass(bayesteer.BayesteerError, ValueError)


def test_unknown_track_name_is_a_track_error_listing_the_project_tracks() -> None:
    with pytest.raises(bayesteer.TrackError, match="oakfield"):
        bayesteer.Track.load("no-such-track")


def test_missing_track_file_is_file_not_found_with_the_file_name(tmp_path) -> None:
    missing = tmp_path / "nope.toml"
    with pytest.raises(FileNotFoundError) as info:
        bayesteer.Track.load(missing)
    assert info.value.filename == str(missing)


def test_malformed_track_file_is_a_track_error_naming_the_file(tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("this is = not [ a track")
    with pytest.raises(bayesteer.TrackError, match="bad.toml"):
        bayesteer.Track.load(bad)


def test_wrong_argument_type_is_a_type_error_saying_what_was_expected() -> None:
    with pytest.raises(TypeError, match="track name or a path"):
        bayesteer.Track.load(42)  # type: ignore[arg-type]
