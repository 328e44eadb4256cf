"""The exception hierarchy: one root, a class per kind, OS errors as Python's."""

from collections.abc import Callable

import numpy as np
import pytest

import bayesteer
import bayesteer.engine

KINDS = [
    bayesteer.TrackError,
    bayesteer.ConfigError,
    bayesteer.ShapeError,
    bayesteer.ArgumentTypeError,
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


def test_bad_values_and_shapes_are_also_value_errors_and_bad_types_type_errors() -> None:
    assert issubclass(bayesteer.ConfigError, ValueError)
    assert issubclass(bayesteer.ShapeError, ValueError)
    assert issubclass(bayesteer.ArgumentTypeError, TypeError)
    for kind in [bayesteer.TrackError, bayesteer.SimulationError, bayesteer.DatasetError]:
        assert not issubclass(kind, ValueError)


def _raises(call: Callable[[], object]) -> BaseException:
    try:
        call()
    except Exception as e:  # noqa: BLE001 (the test is about the class)
        return e
    raise AssertionError(f"{call} raised nothing")


def test_every_error_raised_on_purpose_is_a_bayesteer_error() -> None:
    track = bayesteer.Track.load("oakfield")
    world = bayesteer.World(track)
    batch = bayesteer.engine.WorldBatch(track, 2, threads=1)
    batch.reset(0)
    env = bayesteer.LateralEnv()
    env.reset(seed=0)
    cases: list[tuple[Callable[[], object], type[Exception]]] = [
        (lambda: bayesteer.World(track, dt=-1.0), bayesteer.ConfigError),
        (lambda: bayesteer.World(track, no_such_field=1), bayesteer.ConfigError),
        (lambda: world.step([0.0, 0.0]), bayesteer.ShapeError),
        (lambda: world.step(float("nan")), bayesteer.SimulationError),
        (lambda: world.step_many(np.zeros((2, 2))), bayesteer.ShapeError),
        (lambda: bayesteer.World(track, {"dt": "fast"}), bayesteer.ConfigError),
        (lambda: bayesteer.Track.load(42), bayesteer.ArgumentTypeError),  # type: ignore[arg-type]
        (lambda: batch.step(np.zeros(3)), bayesteer.ShapeError),
        (lambda: bayesteer.engine.WorldBatch(track, 0), bayesteer.ConfigError),
        (lambda: bayesteer.Driver("human"), bayesteer.ConfigError),
        (lambda: bayesteer.Driver.from_callable(3), bayesteer.ArgumentTypeError),
        (lambda: bayesteer.Model.fit(np.zeros((4, 3)), np.zeros(5)), bayesteer.ShapeError),
        (lambda: bayesteer.Supervisor(on_ticks=0), bayesteer.ConfigError),
        (lambda: bayesteer.Supervisor().tick(0, 0.0, [np.nan, 0.1]), bayesteer.ShapeError),
        (lambda: bayesteer.LateralEnv(offset_fraction=2.0), bayesteer.ConfigError),
        (lambda: bayesteer.LateralEnv(render_mode="human"), bayesteer.ConfigError),
        (lambda: bayesteer.LateralEnv(physics_step=2), bayesteer.ConfigError),  # type: ignore[call-arg]
        (lambda: env.reset(options={"startS": 1.0}), bayesteer.ConfigError),
        (lambda: env.step(np.array([np.nan], np.float32)), bayesteer.ShapeError),
        (lambda: bayesteer.LateralVectorEnv(2).reset(options={"x": 1}), bayesteer.ConfigError),
    ]
    for call, kind in cases:
        e = _raises(call)
        assert isinstance(e, kind), f"{e!r} is not a {kind.__name__}"
        assert isinstance(e, bayesteer.BayesteerError), f"{e!r} escapes BayesteerError"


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
