#!/usr/bin/env bash
# Runs a study (default: configs/study-default.toml) with the release binary
# and prints the wall time and where it went: model training (collect +
# train + calibrate) against the cells, and the cells' simulated time and
# ticks per controller, so the ticks per wall second follow.
#
#   benches/study_default.sh [CONFIG] [OUT]      (JOBS=N for --jobs N)
#   benches/study_default.sh --quick             (the built-in quick study)
#
# Needs BAYESTEER_TORCS_DIR (or Debian's torcs-data) for the default study.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--quick" ]; then
    args=(--quick); out=${2:-studies/bench-quick-$(date +%s)}
else
    args=(--config "${1:-configs/study-default.toml}"); out=${2:-studies/bench-default-$(date +%s)}
fi
bin=${BAYESTEER_BIN:-target/release/bayesteer}
[ -x "$bin" ] || cargo build --release -p bayesteer
mkdir -p "$(dirname "$out")"
log="$out.log"
start=$(date +%s.%N)
"$bin" study "${args[@]}" --out "$out" ${JOBS:+--jobs "$JOBS"} 2>"$log" >/dev/null
end=$(date +%s.%N)
python3 - "$out" "$log" "$start" "$end" "${JOBS:-$(nproc)}" <<'PY'
import json, re, sys
out, log, start, end, jobs = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
wall = end - start
train_s = None
for line in open(log):
    m = re.match(r"\[\s*([\d.]+) s\] cells:", line)
    if m:
        train_s = float(m.group(1))
r = json.load(open(f"{out}/results.json"))
cells = r["cells"]
per = {}
for c in cells:
    k = c["controller"]
    t, sim = per.get(k, (0, 0.0))
    per[k] = (t + c["report"]["ticks"], sim + c["report"]["time"])
ticks = sum(t for t, _ in per.values())
sim = sum(s for _, s in per.values())
cell_wall = wall - (train_s or 0.0)
print(f"study {out}: {len(cells)} drives on {jobs} worker(s)")
print(f"wall time            {wall:9.1f} s")
print(f"  models (collect, train, calibrate) {train_s or 0.0:9.1f} s")
print(f"  cells              {cell_wall:9.1f} s  ({cell_wall / max(len(cells), 1):.2f} s per drive)")
print(f"simulated            {sim:9.1f} s in {ticks} ticks: {sim / max(cell_wall, 1e-9):.1f} x real time overall, "
      f"{1e6 * cell_wall * jobs / max(ticks, 1):.1f} us per tick per worker")
print("ticks by controller (share of the cells' work if ticks cost alike):")
for k, (t, s) in per.items():
    print(f"  {k:<14} {t:>10} ticks  {100 * t / max(ticks, 1):5.1f} %  {s:8.1f} s simulated")
PY
