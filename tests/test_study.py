"""A study from Python: a tiny grid from a dict, its rows against the
files the study wrote, the offline sweep as numpy arrays, and bad input
refused as the errors the package documents."""

import csv
import json

import bayesteer
import numpy as np
import pytest
from bayesteer.types import StudyRow
from tiny_study import TINY


def test_a_study_from_a_dict_returns_the_rows_it_wrote(tmp_path) -> None:
    out = tmp_path / "s"
    rows = bayesteer.study(TINY, out=out, jobs=2)
    assert [r["controller"] for r in rows] == ["bnn-std", "bnn-alone", "expert"]
    assert all(r["grid"] == "validation" and r["drives"] == 2 for r in rows)
    # every row has the fields the stubs' StudyRow names, and no other
    fields = set(StudyRow.__annotations__)
    assert all(set(r) - {"curves"} == fields - {"curves"} for r in rows), rows[0].keys()
    with open(out / "results.csv", newline="") as f:
        written = list(csv.DictReader(f))
    for row, line in zip(rows, written, strict=True):
        assert line["controller"] == row["controller"]
        assert float(line["autonomy_share"]) == pytest.approx(row["autonomy_share"], abs=1e-4)
    # The network alone drives everything; the expert nothing.
    alone = rows[1]
    assert alone["autonomy_share"] == 1.0 and rows[2]["autonomy_share"] == 0.0
    # The offline sweep of the alone rows, as arrays of one length.
    curves = alone["curves"]
    assert set(curves) == {"cov", "std"}
    for c in curves.values():
        assert isinstance(c["threshold"], np.ndarray)
        assert c["threshold"].shape == c["crash_rate"].shape == c["autonomy_share"].shape
    assert "curves" not in rows[0]
    results = json.loads((out / "results.json").read_text())
    assert results["controllers"][0]["trigger"].startswith("std:")
    # Not overwritten without force; resumed with nothing left to run.
    with pytest.raises(bayesteer.BayesteerError, match="--force"):
        bayesteer.study(TINY, out=out)
    again = bayesteer.study(TINY, out=out, resume=True)
    assert [r["autonomy_share"] for r in again] == [r["autonomy_share"] for r in rows]


@pytest.mark.parametrize(
    ("change", "named"),
    [
        ({"controllers": ["bnn-magic"]}, "bnn-magic"),
        ({"scenarios": ["icy"]}, "icy"),
        ({"repeats": 0}, "repeats"),
        ({"tracks": ["nowhere"]}, "nowhere"),
        ({"trakcs": []}, "trakcs"),
    ],
)
def test_bad_studies_are_refused_naming_the_field(tmp_path, change, named) -> None:
    config = {**TINY, **change}
    with pytest.raises(bayesteer.BayesteerError, match=named):
        bayesteer.study(config, out=tmp_path / "bad")
    assert not (tmp_path / "bad" / "cells").exists()


def test_a_study_config_that_is_not_a_path_or_dict_is_a_type_error(tmp_path) -> None:
    with pytest.raises(TypeError):
        bayesteer.study(42, out=tmp_path / "x")  # type: ignore[arg-type]
