#!/usr/bin/env bash
# The PX4 SITL campaign of issue 18: N landings and N take-offs against the real PX4 (SITL, SIH
# physics), and the same seeds against our FC model, side by side. One PX4 at a time: each run is
# real time (about 40 s for a landing, 30 s for a take-off, plus PX4's boot).
#
#   tools/px4-campaign.sh [--runs N] [--seed K] [--px4-dir DIR] [--build DIR] [--out DIR]
#
# Writes OUT/<stack>-<scenario>.json (the `vtolpilot sim --json` summaries) and OUT/table.md,
# and prints the table. Stacks: px4 (PX4 SITL, two at a time: --jobs), model (our FC model,
# config/sim.xml) and model-sih (the model with PX4 SIH's measured estimator noise,
# config/sim-px4-sih.xml). precland (PX4 lands itself on our LANDING_TARGET) is PX4 only.
# Default: 20 runs from seed 3000, scenarios landing takeoff precland, --jobs 2,
# ../shared/px4-sitl, build/, out/px4-campaign.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=20 seed=3000 px4_dir=../shared/px4-sitl build=build out=out/px4-campaign jobs=2
scenarios="landing takeoff precland"
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --px4-dir) px4_dir=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --scenarios) scenarios=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    *) sed -n '2,10p' "$0"; exit 2 ;;
  esac
done
mkdir -p "$out"
for scenario in $scenarios; do
  for stack in px4 model model-sih; do
    [ "$scenario" = precland ] && [ "$stack" != px4 ] && continue  # the model has no precland
    case $stack in
      px4) args=(--config config/sim.xml --fc px4-sitl --px4-dir "$px4_dir" --jobs "$jobs") ;;
      model) args=(--config config/sim.xml --jobs 2) ;;
      model-sih) args=(--config config/sim-px4-sih.xml --jobs 2) ;;
    esac
    name=$stack-$scenario
    echo "== $name: $runs runs from seed $seed" >&2
    "$build/vtolpilot" sim "${args[@]}" --scenario "$scenario" --runs "$runs" --seed "$seed" \
      --json --out "$out/$name" >"$out/$name.json" || true  # an unsafe run exits 1: the table shows it
  done
done
/usr/bin/python3 - "$out" "$runs" "$seed" $scenarios <<'PY' | tee "$out/table.md"
import json, sys
out, runs, seed, scenarios = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
def fmt(d, key):
    s = d.get(key) or {}
    if not s or s.get("n", 0) == 0 or s.get("mean") is None:
        return "–"
    return "%.3f / %.3f / %.3f" % (s["mean"], s["p95"], s["max"])
print("| scenario | flight stack | runs | landed / reached | aborted safely | unsafe | "
      "error mean / p95 / max (m) | max tilt (°) | time mean (s) |")
print("|---|---|---|---|---|---|---|---|---|")
for scenario in scenarios:
    for stack in ("px4", "model", "model-sih"):
        path = "%s/%s-%s.json" % (out, stack, scenario)
        if scenario == "precland" and stack != "px4":
            continue
        try:
            d = json.load(open(path))
        except Exception as e:
            print("| %s | %s | – | (no summary: %s) | | | | | |" % (scenario, stack, e))
            continue
        key = "final_drift_m" if scenario.startswith("takeoff") else "touchdown_error_m"
        ok = d["reached"] if scenario.startswith("takeoff") else d["landed"]
        tilt = d.get("max_tilt_deg")
        t = d.get("time_to_land_s") or {}
        print("| %s | %s | %d | %d | %d | %d | %s | %s | %s |" % (
            scenario, {"px4": "PX4 SITL (SIH)", "model": "our FC model",
                       "model-sih": "our FC model, PX4 SIH's estimator noise"}[stack],
            d["runs"], ok,
            d["aborted_safely"], d["unsafe"], fmt(d, key),
            "%.1f" % tilt if tilt is not None else "–",
            "%.1f" % t["mean"] if t.get("mean") is not None else "–"))
print("\nSeeds %s–%d." % (seed, int(seed) + int(runs) - 1))
PY
