#!/usr/bin/env bash
# Every landing and take-off scenario as a Monte-Carlo on our FC model (issue 12): N runs each from
# seed K, one table. The terrain-following scenarios have their own campaign
# (tools/follow-campaign.sh: slower, and judged on height, not touchdown); precland needs PX4.
#
#   tools/montecarlo.sh [--runs N] [--seed K] [--jobs J] [--scenarios "S ..."] [--config FILE]
#                       [--build DIR] [--out DIR]
#
# Writes OUT/<scenario>.json (the `vtolpilot sim --json` summaries), OUT/<scenario>/ (runs,
# plots, the first run's flight directory) and OUT/table.md, and prints the table.
# Default: 100 runs from seed 10000, every scenario below, --jobs 2, config/sim.xml, build/,
# out/montecarlo.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=100 seed=10000 jobs=2 config=config/sim.xml build=build out=out/montecarlo
scenarios="landing landing-gusts takeoff takeoff-wind occlusion no-pad sonar-failure camera-stall link-loss distractors search-fast"
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --scenarios) scenarios=$2; shift 2 ;;
    --config) config=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) sed -n '2,12p' "$0"; exit 2 ;;
  esac
done
mkdir -p "$out"
for scenario in $scenarios; do
  echo "== $scenario: $runs runs from seed $seed" >&2
  start=$(date +%s)
  "$build/vtolpilot" sim --config "$config" --scenario "$scenario" --runs "$runs" --seed "$seed" \
    --jobs "$jobs" --json --out "$out/$scenario" >"$out/$scenario.json" || true  # unsafe exits 1
  echo "$(($(date +%s) - start))" >"$out/$scenario.wall_s"
done
/usr/bin/python3 - "$out" "$runs" "$seed" "$config" $scenarios <<'PY' | tee "$out/table.md"
import json, sys
out, runs, seed, config, scenarios = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:]
def stats(s):
    if not s or s.get("n", 0) == 0 or s.get("mean") is None:
        return "–"
    return "%.3f / %.3f / %.3f" % (s["mean"], s["p95"], s["max"])
print("| scenario | runs | landed / reached | aborted safely | unsafe | touchdown error or drift "
      "mean / p95 / max (m) | max tilt (°) | time mean (s) | retries (total / max) | wall (s) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for scenario in scenarios:
    try:
        d = json.load(open("%s/%s.json" % (out, scenario)))
    except Exception as e:
        print("| %s | – | (no summary: %s) | | | | | | | |" % (scenario, e))
        continue
    takeoff = scenario.startswith("takeoff")
    ok = d["reached"] if takeoff else d["landed"]
    error = d.get("final_drift_m" if takeoff else "touchdown_error_m")
    t = d.get("time_to_land_s") or {}
    try:
        wall = open("%s/%s.wall_s" % (out, scenario)).read().strip()
    except OSError:
        wall = "–"
    print("| %s | %d | %d | %d | %d | %s | %.1f | %s | %d / %d | %s |" % (
        scenario, d["runs"], ok, d["aborted_safely"], d["unsafe"], stats(error),
        d.get("max_tilt_deg") or 0.0,
        "%.1f" % t["mean"] if t.get("mean") is not None else "–",
        d.get("retries", 0), d.get("retries_max", 0), wall))
print("\nSeeds %s–%d, %s, our FC model; error: touchdown from the pad's centre over the landed "
      "runs, drift from above the pad at h1 over the take-offs that reached it." %
      (seed, int(seed) + int(runs) - 1, config))
PY
