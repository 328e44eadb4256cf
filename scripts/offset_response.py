#!/usr/bin/env python3
"""How a network steers back to the centreline: its mean steering (moments
estimator, no MC draws) for the scan of a car put at a lateral offset on a
track, aligned with it, at each offset. A driver that centres steers right
(negative) when it is left of the centre (positive offset) and left when it
is right; a flat row means the network does not correct an offset there.
Writes a markdown table to stdout, a row per (model, track).

    scripts/offset_response.py --models a.safetensors,b.safetensors \\
        --tracks oakfield,torcs:forza [--s 5] [--offsets -1,-0.5,0,0.5,1]

`--s` is the arc length, m, of the place on each track (default 5 m: the
start straight of every project and TORCS track here). Needs the bayesteer
module (pip install .) and, for TORCS tracks, BAYESTEER_TORCS_DIR.
"""

import argparse
import sys
from pathlib import Path

import bayesteer
import numpy as np

# The cruise speed the scans are taken at, m/s (60 mph); a scan does not
# depend on the speed, the world needs one.
SPEED_MPS = 26.8


def floats(text, what):
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        sys.exit(f"offset_response: {what} must be numbers separated by commas, got {text!r}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--models", required=True, help="model files, comma separated")
    p.add_argument("--tracks", required=True, help="track names, comma separated")
    p.add_argument("--s", type=float, default=5.0, help="arc length of the place, m")
    p.add_argument("--offsets", default="-1,-0.5,0,0.5,1", help="offsets left of centre, m")
    a = p.parse_args()
    offsets = floats(a.offsets, "--offsets")
    models = []
    for path in a.models.split(","):
        try:
            models.append((Path(path).stem, bayesteer.Model.load(path)))
        except (OSError, bayesteer.BayesteerError) as e:
            sys.exit(f"offset_response: model {path}: {e}")
    print("| model | track | " + " | ".join(f"{o:+.1f} m" for o in offsets) + " |")
    print("|---|---|" + "---|" * len(offsets))
    for track in a.tracks.split(","):
        try:
            world = bayesteer.World(track)
            scans = [
                np.asarray(
                    world.reset(s=a.s, offset_m=o, heading_error=0.0, speed_mps=SPEED_MPS),
                    dtype=np.float32,
                )
                for o in offsets
            ]
        except bayesteer.BayesteerError as e:
            sys.exit(f"offset_response: track {track}: {e}")
        for name, model in models:
            steer = model.predict(np.stack(scans), estimator="moments")["mean"]
            print(f"| {name} | {track} | " + " | ".join(f"{v:+.4f}" for v in steer) + " |")


if __name__ == "__main__":
    main()
