"""The installed package imports and reports the crate's version."""

import re

import bayesteer


def test_version_is_semver() -> None:
    assert re.fullmatch(r"\d+\.\d+\.\d+", bayesteer.__version__)
