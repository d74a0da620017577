#!/usr/bin/env bash
# The PX4 SITL campaign of issue 18: N landings and N take-offs against the real PX4 (SITL, SIH
# physics), and the same seeds against our FC model, side by side. One PX4 at a time: each run is
# real time (about 40 s for a landing, 30 s for a take-off, plus PX4's boot).
#
#   tools/px4-campaign.sh [--runs N] [--seed K] [--px4-dir DIR] [--build DIR] [--out DIR]
#                         [--scenarios "S ..."] [--jobs J]
#
# Writes OUT/<stack>-<scenario>.json (the `vtolpilot sim --json` summaries) and OUT/table.md,
# and prints the table. Stacks: px4 (PX4 SITL, two at a time: --jobs), model (our FC model,
# config/sim.xml) and model-sih (the model with PX4 SIH's measured estimator noise,
# config/sim-px4-sih.xml). precland (PX4 lands itself on our LANDING_TARGET) is PX4 only.
# Default: 20 runs from seed 3000, scenarios landing takeoff precland, --jobs 2,
# ../shared/px4-sitl, build/, out/px4-campaign.
set -euo pipefail
cd "$(dirname "$0")/.."
. tools/lib/campaign.sh
runs=20 seed=3000 px4_dir=../shared/px4-sitl build=build out=out/px4-campaign jobs=2
scenarios="landing takeoff precland"
campaign_parse "runs seed px4-dir build out scenarios jobs" 14 "$@"
mkdir -p "$out"
for scenario in $scenarios; do
  for stack in px4 model model-sih; do
    [ "$scenario" = precland ] && [ "$stack" != px4 ] && continue  # the model has no precland
    case $stack in
      px4) args=(--config config/sim.xml --fc px4-sitl --px4-dir "$px4_dir" --jobs "$jobs") ;;
      model) args=(--config config/sim.xml --jobs 2) ;;
      model-sih) args=(--config config/sim-px4-sih.xml --jobs 2) ;;
    esac
    campaign_sim "$stack-$scenario" "${args[@]}" --scenario "$scenario" --runs "$runs" \
      --seed "$seed"
  done
done
campaign_table "$out" "$runs" "$seed" $scenarios <<'PY'
import sys
from campaign import header, load, missing_row, number, row, seeds, stats
out, runs, seed, scenarios = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
names = {"px4": "PX4 SITL (SIH)", "model": "our FC model",
         "model-sih": "our FC model, PX4 SIH's estimator noise"}
columns = ("scenario", "flight stack", "runs", "landed / reached", "aborted safely", "unsafe",
           "error mean / p95 / max (m)", "max tilt (°)", "time mean (s)")
header(*columns)
for scenario in scenarios:
    for stack in ("px4", "model", "model-sih"):
        if scenario == "precland" and stack != "px4":
            continue
        d, why = load("%s/%s-%s.json" % (out, stack, scenario))
        if d is None:
            missing_row(len(columns), scenario, names[stack], "–", reason=why)
            continue
        takeoff = scenario.startswith("takeoff")
        row(scenario, names[stack], d["runs"], d["reached"] if takeoff else d["landed"],
            d["aborted_safely"], d["unsafe"],
            stats(d.get("final_drift_m" if takeoff else "touchdown_error_m")),
            number(d.get("max_tilt_deg")), number((d.get("time_to_land_s") or {}).get("mean")))
print("\n%s." % seeds(seed, runs))
PY
