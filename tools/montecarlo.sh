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
. tools/lib/campaign.sh
runs=100 seed=10000 jobs=2 config=config/sim.xml build=build out=out/montecarlo
scenarios="landing landing-gusts takeoff takeoff-wind occlusion no-pad sonar-failure camera-stall link-loss distractors search-fast two-sonars-dead decoy-pad gps-glitch gusts-5 pilot-takeover-search pilot-takeover-descend pilot-takeover-touchdown pilot-takeover-ascend nav-land-repeated fc-refuses-control fc-refuses-arming land-on-ground fc-reboot serial-garbage lossy-link frame-drops exposure-jitter sonar-stuck sloped-ground sloped-pad"
campaign_parse "runs seed jobs scenarios config build out" 12 "$@"
mkdir -p "$out"
for scenario in $scenarios; do
  campaign_sim "$scenario" --config "$config" --scenario "$scenario" --runs "$runs" \
    --seed "$seed" --jobs "$jobs"
done
campaign_table "$out" "$runs" "$seed" "$config" $scenarios <<'PY'
import sys
from campaign import header, load, missing_row, number, row, seeds, stats, wall
out, runs, seed, config, scenarios = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:]
columns = ("scenario", "expected", "runs", "landed / reached", "aborted safely", "unsafe",
           "not as expected",
           "touchdown error or drift mean / p95 / max (m)", "max tilt (°)", "time mean (s)",
           "retries (total / max)", "wall (s)")
header(*columns)
for scenario in scenarios:
    d, why = load("%s/%s.json" % (out, scenario))
    if d is None:
        missing_row(len(columns), scenario, "–", "–", reason=why)
        continue
    takeoff = scenario.startswith("takeoff")
    row(scenario, d.get("expected", "–"), d["runs"], d["reached"] if takeoff else d["landed"],
        d["aborted_safely"], d["unsafe"], d.get("unexpected", "–"),
        stats(d.get("final_drift_m" if takeoff else "touchdown_error_m")),
        number(d.get("max_tilt_deg")), number((d.get("time_to_land_s") or {}).get("mean")),
        "%d / %d" % (d.get("retries", 0), d.get("retries_max", 0)),
        wall("%s/%s.wall_s" % (out, scenario)))
print("\n%s, %s, our FC model; error: touchdown from the pad's centre over the landed runs, "
      "drift from above the pad at h1 over the take-offs that reached it." %
      (seeds(seed, runs), config))
PY
