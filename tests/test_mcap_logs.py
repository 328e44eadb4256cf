"""The MCAP logs bayesteer writes, read by the official Python `mcap` reader.

Collects a short real dataset (the PID expert on the training track, 19
beams) through the Python module in each encoding, protobuf (the default)
and JSON, with the same seed, then checks with `mcap` (PyPI, the reference
reader) that each file reads, seeking and streaming with CRC checks; with
`jsonschema` that every message on a Foxglove channel validates against
Foxglove's official schema (../shared/foxglove-schemas) and every message
on our own channels against the schema embedded in the JSON file; and, with
`mcap-protobuf-support` decoding the protobuf file by the descriptors it
carries, that the protobuf messages validate against the same JSON Schemas
and carry the same values as the JSON ones. A drive log (its uncertainty
and handover channels) is checked the same way.
"""

import json
import math
import os
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

mcap_reader = pytest.importorskip("mcap.reader", reason="needs the `mcap` package (PyPI)")
mcap_stream = pytest.importorskip("mcap.stream_reader")
jsonschema = pytest.importorskip("jsonschema", reason="needs the `jsonschema` package")
mcap_protobuf = pytest.importorskip(
    "mcap_protobuf.decoder", reason="needs the `mcap-protobuf-support` package"
)

REPO = Path(__file__).resolve().parents[1]
SCHEMAS = (REPO / ".." / "shared" / "foxglove-schemas").resolve()
TOPICS = {
    "/scan": "foxglove.LaserScan",
    "/tf": "foxglove.FrameTransform",
    "/track": "foxglove.SceneUpdate",
    "/rays": "foxglove.SceneUpdate",
    "/command": "bayesteer.Command",
}
ENCODINGS = {"json": "jsonschema", "protobuf": "protobuf"}


def _official_schemas() -> dict[str, Any]:
    if not SCHEMAS.is_dir():
        if os.environ.get("BAYESTEER_REQUIRE_TORCS") == "1":
            pytest.fail(f"{SCHEMAS} is missing and BAYESTEER_REQUIRE_TORCS=1")
        pytest.skip(f"the official Foxglove schemas are not at {SCHEMAS}")
    return {
        json.loads(p.read_text())["title"]: p for p in sorted(SCHEMAS.glob("*.json"))
    }


TICKS: int = 0  # set by the fixture: the samples collect wrote


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A real dataset in each encoding: the PID expert on the training track
    for 1.2 s, the same seed."""
    global TICKS
    import bayesteer

    out = tmp_path_factory.mktemp("logs")
    paths = {}
    for encoding in ENCODINGS:
        path = out / f"x-{encoding}.mcap"
        kw = {} if encoding == "protobuf" else {"log_encoding": encoding}
        summary = bayesteer.collect(
            path, track="oakfield", speeds_mph=[40.0], every=1, time_per_lap_s=1.2, **kw
        )
        TICKS = summary["samples"]
        assert TICKS > 500
        assert path.exists() and not Path(str(path) + ".partial").exists()
        paths[encoding] = path
    return paths


@pytest.fixture(scope="module", params=list(ENCODINGS))
def log_path(request: pytest.FixtureRequest, logs: dict[str, Path]) -> Path:
    return logs[request.param]


def _messages(path: Path) -> Iterator[tuple[Any, Any, Any]]:
    with path.open("rb") as f:
        reader = mcap_reader.make_reader(f, validate_crcs=True)
        yield from reader.iter_messages()


def _proto_to_dict(message: Any) -> dict[str, Any]:
    """Every field of a protobuf message, defaults included, as the JSON
    form has them (enums as numbers, 64-bit integers as numbers, and
    google.protobuf.Timestamp / Duration as {sec, nsec}, as Foxglove reads
    them)."""
    if message.DESCRIPTOR.full_name in ("google.protobuf.Timestamp", "google.protobuf.Duration"):
        return {"sec": message.seconds, "nsec": message.nanos}
    out: dict[str, Any] = {}
    for field in message.DESCRIPTOR.fields:
        if field.has_presence and not field.message_type and not message.HasField(field.name):
            continue
        value = getattr(message, field.name)
        if field.message_type is not None:
            if field.is_repeated:
                out[field.name] = [_proto_to_dict(v) for v in value]
            else:
                out[field.name] = _proto_to_dict(value)
        elif field.is_repeated:
            out[field.name] = list(value)
        else:
            out[field.name] = value
    return out


def _decoded(path: Path) -> Iterator[tuple[Any, Any, Any, dict[str, Any]]]:
    """(schema, channel, message, body) with the body decoded as its
    channel's message encoding says."""
    factory = mcap_protobuf.DecoderFactory()
    decoders: dict[int, Any] = {}
    for schema, channel, message in _messages(path):
        if channel.message_encoding == "json":
            body = json.loads(message.data)
        else:
            assert channel.message_encoding == "protobuf"
            if schema.id not in decoders:
                decoders[schema.id] = factory.decoder_for(channel.message_encoding, schema)
            body = _proto_to_dict(decoders[schema.id](message.data))
        yield schema, channel, message, body


def _same(a: Any, b: Any, at: str) -> None:
    """JSON and protobuf values agree: JSON writes f32 ranges in their
    shortest form and a non-finite double as null."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), f"{at}: {a} vs {b}"
        for k in a:
            _same(a[k], b[k], f"{at}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{at}: {len(a)} vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{at}[{i}]")
    elif a is None:
        assert isinstance(b, float) and not math.isfinite(b), f"{at}: null vs {b}"
    elif isinstance(a, float) or isinstance(b, float):
        assert a == pytest.approx(b, rel=1e-7, abs=1e-12), f"{at}: {a} vs {b}"
    else:
        assert a == b, f"{at}: {a} vs {b}"


def test_the_summary_lists_our_channels(log_path: Path) -> None:
    with log_path.open("rb") as f:
        summary = mcap_reader.make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
    channels = {c.topic: c for c in summary.channels.values()}
    assert {t: summary.schemas[c.schema_id].name for t, c in channels.items()} == TOPICS
    encoding = log_path.stem.split("-")[-1]
    for c in channels.values():
        assert c.message_encoding == encoding
        assert summary.schemas[c.schema_id].encoding == ENCODINGS[encoding]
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
    validators: dict[str, Any] = {}
    checked: Counter = Counter()
    for schema, channel, _, body in _decoded(log_path):
        if not schema.name.startswith("foxglove."):
            continue
        assert schema.name in official, f"{schema.name} is not an official schema"
        official_text = official[schema.name].read_bytes()
        if schema.encoding == "jsonschema":
            assert schema.data == official_text, f"{channel.topic}: not the official schema"
        if schema.name not in validators:
            doc = json.loads(official_text)
            cls = jsonschema.validators.validator_for(doc)
            cls.check_schema(doc)
            validators[schema.name] = cls(doc)
        validators[schema.name].validate(body)
        checked[channel.topic] += 1
    assert checked["/scan"] == TICKS and checked["/tf"] == TICKS
    assert checked["/track"] == 1 and checked["/rays"] > 0


def _own_schemas(json_log: Path) -> dict[str, Any]:
    """Our own channels' JSON Schemas, as the JSON log embeds them."""
    with json_log.open("rb") as f:
        summary = mcap_reader.make_reader(f).get_summary()
    assert summary is not None
    out = {}
    for schema in summary.schemas.values():
        if not schema.name.startswith("foxglove."):
            doc = json.loads(schema.data)
            assert doc["title"] == schema.name
            out[schema.name] = doc
    return out


def test_own_channels_validate_against_their_schema(
    log_path: Path, logs: dict[str, Path]
) -> None:
    docs = _own_schemas(logs["json"])
    checked = 0
    for schema, _, _, body in _decoded(log_path):
        if schema.name.startswith("foxglove."):
            continue
        jsonschema.validate(body, docs[schema.name])
        checked += 1
    assert checked == TICKS


def _bodies(path: Path) -> list[tuple[str, int, dict[str, Any]]]:
    return [(c.topic, m.log_time, body) for _, c, m, body in _decoded(path)]


def test_both_encodings_carry_the_same_messages(logs: dict[str, Path]) -> None:
    a, b = _bodies(logs["json"]), _bodies(logs["protobuf"])
    assert [(t, lt) for t, lt, _ in a] == [(t, lt) for t, lt, _ in b]
    for (topic, log_time, x), (_, _, y) in zip(a, b):
        _same(x, y, f"{topic}@{log_time}")
    sizes = {e: p.stat().st_size for e, p in logs.items()}
    assert sizes["protobuf"] < sizes["json"], sizes


def test_scans_and_commands_share_log_times(log_path: Path) -> None:
    times: dict[str, list] = {"/scan": [], "/command": []}
    for _, channel, message, body in _decoded(log_path):
        if channel.topic in times:
            times[channel.topic].append(message.log_time)
            if channel.topic == "/scan":
                ts = body["timestamp"]
                assert ts["sec"] * 1_000_000_000 + ts["nsec"] == message.log_time
                assert len(body["ranges"]) == 19 and body["frame_id"] == "car"
    assert times["/scan"] == times["/command"]
    assert times["/scan"] == sorted(set(times["/scan"]))


@pytest.fixture(scope="module")
def drive_logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A 1.5 s supervised drive in each encoding, the same seed: a handover
    after 50 ticks (the trigger holds from the start)."""
    import bayesteer

    base = tmp_path_factory.mktemp("drive")
    data = base / "d.mcap"
    bayesteer.collect(data, track="oakfield", speeds_mph=[30.0], laps=1, every=20, seed=1)
    model = base / "m.safetensors"
    bayesteer.train(data, model, kind="bnn", hidden=[8], epochs=1, seed=0)
    out = {}
    for encoding in ENCODINGS:
        run = base / encoding
        report, _ = bayesteer.drive(
            model, track="oakfield", time_limit_s=1.5, samples=5, out=str(run),
            log_encoding=encoding, supervisor={"trigger": "std:0", "on_ticks": 50},
        )
        assert report["handover_count"] == 1
        out[encoding] = run / "drive.mcap"
    return out


def test_a_drive_log_has_the_same_uncertainty_and_handovers_in_both(
    drive_logs: dict[str, Path],
) -> None:
    docs = _own_schemas(drive_logs["json"])
    assert {"bayesteer.Uncertainty", "bayesteer.Handover"} <= docs.keys()
    a, b = _bodies(drive_logs["json"]), _bodies(drive_logs["protobuf"])
    assert [(t, lt) for t, lt, _ in a] == [(t, lt) for t, lt, _ in b]
    topics = Counter(t for t, _, _ in b)
    assert topics["/handover"] == 1 and topics["/uncertainty"] > 0
    for (topic, log_time, x), (_, _, y) in zip(a, b):
        _same(x, y, f"{topic}@{log_time}")
    for schema, _, _, body in _decoded(drive_logs["protobuf"]):
        if schema.name in docs:
            jsonschema.validate(body, docs[schema.name])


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
