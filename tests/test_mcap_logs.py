"""The MCAP logs bayesteer writes, read by the official Python `mcap` reader.

Collects a short real dataset (the PID expert on the training track, 19
beams) through the Python module, then checks with `mcap` (PyPI, the reference reader)
that the file reads, seeking and streaming with CRC checks, and with
`jsonschema` that every message on a Foxglove channel validates against
Foxglove's official schema (../shared/foxglove-schemas) and every message
on our own channels against the schema embedded in the file.
"""

import json
import os
from collections import Counter
from pathlib import Path
from typing import Any, Dict, Iterator, Tuple

import pytest

mcap_reader = pytest.importorskip("mcap.reader", reason="needs the `mcap` package (PyPI)")
mcap_stream = pytest.importorskip("mcap.stream_reader")
jsonschema = pytest.importorskip("jsonschema", reason="needs the `jsonschema` package")

REPO = Path(__file__).resolve().parents[1]
SCHEMAS = (REPO / ".." / "shared" / "foxglove-schemas").resolve()
TOPICS = {
    "/scan": "foxglove.LaserScan",
    "/tf": "foxglove.FrameTransform",
    "/track": "foxglove.SceneUpdate",
    "/rays": "foxglove.SceneUpdate",
    "/command": "bayesteer.Command",
}


def _official_schemas() -> Dict[str, Any]:
    if not SCHEMAS.is_dir():
        if os.environ.get("BAYESTEER_REQUIRE_TORCS") == "1":
            pytest.fail(f"{SCHEMAS} is missing and BAYESTEER_REQUIRE_TORCS=1")
        pytest.skip(f"the official Foxglove schemas are not at {SCHEMAS}")
    return {
        json.loads(p.read_text())["title"]: p for p in sorted(SCHEMAS.glob("*.json"))
    }


TICKS: int = 0  # set by the fixture: the samples collect wrote


@pytest.fixture(scope="module")
def log_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real dataset: the PID expert on the training track for 1.2 s."""
    global TICKS
    import bayesteer

    out = tmp_path_factory.mktemp("logs") / "x.mcap"
    summary = bayesteer.collect(
        out, track="oakfield", speeds_mph=[40.0], every=1, time_per_lap_s=1.2
    )
    TICKS = summary["samples"]
    assert TICKS > 500
    assert out.exists() and not Path(str(out) + ".partial").exists()
    return out


def _messages(path: Path) -> Iterator[Tuple[Any, Any, Any]]:
    with path.open("rb") as f:
        reader = mcap_reader.make_reader(f, validate_crcs=True)
        yield from reader.iter_messages()


def test_the_summary_lists_our_channels(log_path: Path) -> None:
    with log_path.open("rb") as f:
        summary = mcap_reader.make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
    channels = {c.topic: c for c in summary.channels.values()}
    assert {t: summary.schemas[c.schema_id].name for t, c in channels.items()} == TOPICS
    for c in channels.values():
        assert c.message_encoding == "json"
        assert summary.schemas[c.schema_id].encoding == "jsonschema"
    assert summary.chunk_indexes, "the file is chunked and indexed"
    counts = summary.statistics.channel_message_counts
    by_topic = {channels_topic: counts[c.id] for channels_topic, c in channels.items()}
    assert by_topic["/scan"] == by_topic["/tf"] == by_topic["/command"] == TICKS
    assert by_topic["/track"] == 1


def test_every_message_reads_and_counts_match(log_path: Path) -> None:
    seen = Counter(channel.topic for _, channel, _ in _messages(log_path))
    with log_path.open("rb") as f:
        summary = mcap_reader.make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
    assert sum(seen.values()) == summary.statistics.message_count
    # The streaming reader checks the data section CRC too.
    with log_path.open("rb") as f:
        records = list(mcap_stream.StreamReader(f, validate_crcs=True).records)
    assert len(records) > sum(seen.values())


def test_foxglove_messages_validate_against_the_official_schemas(log_path: Path) -> None:
    official = _official_schemas()
    validators: Dict[str, Any] = {}
    checked = Counter()
    for schema, channel, message in _messages(log_path):
        if not schema.name.startswith("foxglove."):
            continue
        assert schema.name in official, f"{schema.name} is not an official schema"
        official_text = official[schema.name].read_bytes()
        assert schema.data == official_text, f"{channel.topic}: schema is not the official one"
        if schema.name not in validators:
            doc = json.loads(official_text)
            cls = jsonschema.validators.validator_for(doc)
            cls.check_schema(doc)
            validators[schema.name] = cls(doc)
        validators[schema.name].validate(json.loads(message.data))
        checked[channel.topic] += 1
    assert checked["/scan"] == TICKS and checked["/tf"] == TICKS
    assert checked["/track"] == 1 and checked["/rays"] > 0


def test_own_channels_validate_against_their_embedded_schema(log_path: Path) -> None:
    checked = 0
    for schema, channel, message in _messages(log_path):
        if schema.name.startswith("foxglove."):
            continue
        doc = json.loads(schema.data)
        assert doc["title"] == schema.name
        jsonschema.validate(json.loads(message.data), doc)
        checked += 1
    assert checked == TICKS


def test_scans_and_commands_share_log_times(log_path: Path) -> None:
    times: Dict[str, list] = {"/scan": [], "/command": []}
    for _, channel, message in _messages(log_path):
        if channel.topic in times:
            times[channel.topic].append(message.log_time)
            body = json.loads(message.data)
            if channel.topic == "/scan":
                ts = body["timestamp"]
                assert ts["sec"] * 1_000_000_000 + ts["nsec"] == message.log_time
                assert len(body["ranges"]) == 19 and body["frame_id"] == "car"
    assert times["/scan"] == times["/command"]
    assert times["/scan"] == sorted(set(times["/scan"]))


def test_the_metadata_record_describes_the_dataset(log_path: Path) -> None:
    with log_path.open("rb") as f:
        records = list(mcap_reader.make_reader(f).iter_metadata())
    assert [m.name for m in records] == ["bayesteer"]
    meta = records[0].metadata
    assert meta["kind"] == "dataset"
    assert meta["format"] == "bayesteer-log/1"
    assert len(json.loads(meta["sensor"])["angles_deg"]) == 19
    assert json.loads(meta["car"])["mass"] == 1150.0
    assert meta["track"] == "oakfield"
    assert int(meta["seed"]) == 0
    assert meta["program_version"]
