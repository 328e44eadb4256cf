#!/usr/bin/env python3
"""Design helper for bayesteer track files: makes a loop close exactly.

Usage:
    python3 tracks/close_loop.py TRACK.toml STRAIGHT_A STRAIGHT_B [--write]

The end position of a track is linear in the lengths of its straights (a
straight's direction does not depend on any length), so two straights whose
directions are not parallel can always be sized to bring the end back onto the
start. This script builds the centreline as bayesteer does (spirals cut into
sub-steps of linearly spaced radii sharing one length), solves the 2x2 system
for the lengths of the two named straights, prints them (and with --write puts
them into the file), and reports the heading mismatch, which only the arcs
decide: left arcs minus right arcs must sum to +-360 degrees. It also prints a
coarse ASCII map and warns when the centreline crosses itself.

Only the Python standard library is needed (3.11+ for tomllib).
"""

import math
import re
import sys
import tomllib

STEP = 2.0  # DEFAULT_SPIRAL_STEP_LENGTH in crates/sim/src/track/toml_format.rs


def pieces(seg):
    """(length, signed curvature) sub-steps of a segment, in metres."""
    kind = seg["type"]
    if kind == "straight":
        return [(seg["length"], 0.0)]
    r0 = seg["radius"]
    r1 = seg.get("end_radius", r0)
    a = math.radians(seg["arc"])
    sg = 1.0 if kind == "left" else -1.0
    if r0 == r1:
        return [(r0 * a, sg / r0)]
    n = seg.get("steps") or max(2, int(0.5 * (r0 + r1) * a / STEP) + 1)
    radii = [r0 + k * (r1 - r0) / (n - 1) for k in range(n)]
    l = a / sum(1.0 / r for r in radii)
    return [(l, sg / r) for r in radii]


def walk(segments, sample=5.0):
    """End pose, heading at each segment start, and sampled centreline."""
    x = y = h = 0.0
    heads, pts = [], [(0.0, 0.0)]
    for seg in segments:
        heads.append(h)
        for l, k in pieces(seg):
            n = max(1, int(l / sample))
            for j in range(1, n + 1):
                d = l * j / n
                if k == 0.0:
                    px, py = x + d * math.cos(h), y + d * math.sin(h)
                else:
                    px = x + (math.sin(h + k * d) - math.sin(h)) / k
                    py = y - (math.cos(h + k * d) - math.cos(h)) / k
                pts.append((px, py))
            x, y = pts[-1]
            h += k * l
    return (x, y, h), heads, pts


def crosses(pts, skip=8):
    def ccw(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    segs = list(zip(pts, pts[1:]))
    n = len(segs)
    for i in range(n):
        a, b = segs[i]
        for j in range(i + skip, n):
            if i + n - j < skip:
                continue
            c, d = segs[j]
            if (ccw(a, b, c) * ccw(a, b, d) < 0) and (ccw(c, d, a) * ccw(c, d, b) < 0):
                return a
    return None


def ascii_map(pts, cols=100, rows=45):
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    sc = max((x1 - x0) / (cols - 1), (y1 - y0) / (rows - 1) * 0.5) or 1.0
    grid = [[" "] * cols for _ in range(rows)]
    for x, y in pts:
        c = int((x - x0) / sc)
        r = rows - 1 - int((y - y0) / (2 * sc))
        if 0 <= r < rows and 0 <= c < cols:
            grid[r][c] = "#"
    grid[rows - 1 - int((0 - y0) / (2 * sc))][int((0 - x0) / sc)] = "S"
    return "\n".join("".join(r).rstrip() for r in grid)


def main(argv):
    if len(argv) < 4:
        sys.exit(__doc__)
    path, na, nb = argv[1], argv[2], argv[3]
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    unit = {"m": 1.0, "km": 1000.0, "ft": 0.304801}.get(doc.get("unit", "m"))
    if unit != 1.0:
        sys.exit("this helper only handles files in metres")
    segs = doc["segment"]
    idx = {s.get("name"): i for i, s in enumerate(segs)}
    ia, ib = idx[na], idx[nb]
    for i in (ia, ib):
        segs[i]["length"] = 0.0
    (ex, ey, eh), heads, _ = walk(segs)
    da = (math.cos(heads[ia]), math.sin(heads[ia]))
    db = (math.cos(heads[ib]), math.sin(heads[ib]))
    det = da[0] * db[1] - da[1] * db[0]
    if abs(det) < 1e-9:
        sys.exit("the two straights are parallel: pick two that are not")
    # Solve la * da + lb * db = -(ex, ey).
    la = (-ex * db[1] + ey * db[0]) / det
    lb = (-ey * da[0] + ex * da[1]) / det
    print(f"{na}: length = {la:.4f}\n{nb}: length = {lb:.4f}")
    if la <= 0 or lb <= 0:
        print("WARNING: a solved length is not positive; change the layout")
    segs[ia]["length"], segs[ib]["length"] = la, lb
    (ex, ey, eh), _, pts = walk(segs)
    total = sum(l for s in segs for l, _ in pieces(s))
    mismatch = (math.degrees(eh) + 180) % 360 - 180
    print(f"gap = {math.hypot(ex, ey):.6f} m, heading mismatch = {mismatch:.6f} deg")
    print(f"turning = {math.degrees(eh):.3f} deg, length = {total:.2f} m")
    hit = crosses(pts)
    if hit:
        print(f"WARNING: the centreline crosses itself near ({hit[0]:.0f}, {hit[1]:.0f})")
    print(ascii_map(pts))
    if "--write" in argv:
        text = open(path).read()
        for name, length in ((na, la), (nb, lb)):
            pat = re.compile(
                r'(name\s*=\s*"' + re.escape(name) + r'"[^\[]*?length\s*=\s*)[-0-9.eE+]+'
            )
            text, n = pat.subn(lambda m: m.group(1) + f"{length:.4f}", text, count=1)
            if n != 1:
                sys.exit(f"could not find `length` after name = \"{name}\"")
        open(path, "w").write(text)
        print(f"wrote {path}")


if __name__ == "__main__":
    main(sys.argv)
