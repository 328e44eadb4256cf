"""The takeover check from Python: a small project track end to end, the
summary against states.csv, and bad input refused by name."""

import csv

import bayesteer
import pytest


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> str:
    d = tmp_path_factory.mktemp("tc")
    bayesteer.collect(d / "d.mcap", track="oakfield", speeds_mph=[45.0], laps=1,
                      driver="pid", every=10, seed=1)
    out = d / "bnn.safetensors"
    bayesteer.train(d / "d.mcap", out, kind="bnn", hidden=[16, 8], epochs=2, seed=0)
    return str(out)


def test_the_summary_counts_what_states_csv_holds(model: str, tmp_path) -> None:
    out = tmp_path / "tc"
    s = bayesteer.takeover_check(model, "oakfield", out=out, every_m=80.0, perturbed=1,
                                 horizon_s=2.0, samples=10, jobs=2)
    assert s["track"] == "oakfield"
    assert [d["driver"] for d in s["drivers"]] == ["mpc", "pid"]
    with open(out / "states.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for d in s["drivers"]:
        mine = [r for r in rows if r["driver"] == d["driver"]]
        assert len(mine) == d["states"] > 0
        assert sum(r["recovered"] == "true" for r in mine) == d["recovered"]
        assert d["recovered_fraction"] == pytest.approx(d["recovered"] / d["states"])
        beyond = [r["beyond_grip"] == "true" for r in mine]
        # beyond grip where the stop needs more than the room (rounded to 4 decimals)
        need = [float(r["room_needed"]) for r in mine]
        assert all(b == (x > 1.0) for b, x in zip(beyond, need, strict=True) if abs(x - 1.0) > 1e-4)
        assert sum(beyond) == d["beyond_grip_states"]
        assert sum(r["first_response"] == "true" for r in mine) == d["first_responses"]
        assert d["recovered_within_grip"] == sum(
            r["recovered"] == "true" and not b for r, b in zip(mine, beyond, strict=True))
    assert s["states"] == s["drivers"][0]["states"]
    # No manoeuvre search unless asked: no count, and no row searched.
    assert all("failed_recoverable" not in d for d in s["drivers"])
    assert all(r["manoeuvre"] == "" for r in rows)
    with pytest.raises(bayesteer.BayesteerError, match="--force"):
        bayesteer.takeover_check(model, "oakfield", out=out)


@pytest.mark.parametrize(
    ("kwargs", "named"),
    [
        ({"cruise_mph": 0.0}, "cruise_mph"),
        ({"horizon_s": -1.0}, "horizon_s"),
        ({"drivers": ["human"]}, "human"),
        ({"every_meters": 5.0}, "every_meters"),
    ],
)
def test_bad_input_is_refused_by_name(model: str, tmp_path, kwargs, named) -> None:
    with pytest.raises((bayesteer.BayesteerError, ValueError), match=named):
        bayesteer.takeover_check(model, "oakfield", out=tmp_path / "x", **kwargs)
    assert not (tmp_path / "x" / "summary.json").exists()


def test_an_unknown_track_is_named(model: str, tmp_path) -> None:
    with pytest.raises(bayesteer.BayesteerError, match="nowhere"):
        bayesteer.takeover_check(model, "nowhere", out=tmp_path / "x")
