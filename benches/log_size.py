"""What a drive log costs per minute of driving, in each encoding and at
each log rate (a measurement script, not a test).

Drives one model on a project track for a fixed simulated time with the
network at the wheel, once per (encoding, log_every), and prints the size
of drive.mcap per simulated minute and the ratio to JSON at the same rate.
With no --model it collects and trains a small BNN on oakfield first (the
size hardly depends on the network: every logged tick has the same
channels).

    .venv/bin/python benches/log_size.py [--model M] [--track oakfield] [--seconds 60]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import bayesteer

ENCODINGS = ("protobuf", "json")
RATES = (1, 5, 10)


def small_model(base: Path) -> Path:
    data = base / "d.mcap"
    bayesteer.collect(data, track="oakfield", speeds_mph=[50.0], laps=1, every=5, seed=0)
    model = base / "m.safetensors"
    bayesteer.train(data, model, kind="bnn", hidden=[32, 16], epochs=5, seed=0)
    return model


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", type=Path, help="model file (default: train a small BNN)")
    ap.add_argument("--track", default="oakfield")
    ap.add_argument("--seconds", type=float, default=60.0, help="simulated time per drive")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp)
        model = args.model or small_model(base)
        sizes: dict[tuple[str, int], float] = {}
        for every in RATES:
            for encoding in ENCODINGS:
                run = base / f"{encoding}-{every}"
                report, _ = bayesteer.drive(
                    model, track=args.track, laps=100, time_limit_s=args.seconds, samples=30,
                    out=str(run), log_every=every, log_encoding=encoding,
                )
                minutes = report["ticks"] * 0.002 / 60.0
                sizes[(encoding, every)] = (run / "drive.mcap").stat().st_size / 1e6 / minutes
        print(f"drive.mcap per simulated minute, {args.track}, 500 Hz control, LZ4 chunks")
        print()
        print("| log every | ticks logged per s | protobuf (MB/min) | json (MB/min) | protobuf / json |")
        print("|---|---|---|---|---|")
        for every in RATES:
            p, j = sizes[("protobuf", every)], sizes[("json", every)]
            print(f"| {every} | {500 // every} | {p:.2f} | {j:.2f} | {p / j:.2f} |")


if __name__ == "__main__":
    main()
