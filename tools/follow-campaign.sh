#!/usr/bin/env bash
# The terrain-following campaign of issue 13: every follow scenario as a Monte-Carlo, each flown
# with the height sources fused (the default priority vision,laser,sonar with blending), on the
# vision map alone, and on the altimeter alone (the FC's downward rangefinder), on our FC model.
#
#   tools/follow-campaign.sh [--runs N] [--seed K] [--jobs J] [--scenarios "S ..."]
#                            [--sources "fused vision laser sonar"] [--build DIR] [--out DIR]
#
# Writes OUT/<scenario>-<sources>.json (the `vtolpilot sim --json` summaries) and OUT/table.md,
# and prints the table. A source set is config/sim.xml with <flight><terrain_following><sources
# priority="..."> (vision alone, laser alone, sonar alone: no blending) written into OUT/.
# Default: 20 runs from seed 7000, every follow-* scenario, fused vision laser, --jobs 2, build/,
# out/follow-campaign.
set -euo pipefail
cd "$(dirname "$0")/.."
. tools/lib/campaign.sh
runs=20 seed=7000 jobs=2 build=build out=out/follow-campaign
scenarios="follow-hills follow-hills-slow follow-low follow-step follow-slope follow-featureless follow-high"
sources="fused vision laser"
campaign_parse "runs seed jobs scenarios sources build out" 13 "$@"
mkdir -p "$out"
for set in $sources; do
  case $set in
    fused) element='' ;;
    vision | laser | sonar) element="<flight><terrain_following><sources priority=\"$set\" blend=\"false\"/></terrain_following></flight>" ;;
    *) echo "unknown source set '$set' (fused vision laser sonar)" >&2; exit 2 ;;
  esac
  # The shipped simulator configuration with this set's sources before its <sim>.
  sed "s|^  <sim |  $element\n  <sim |" config/sim.xml >"$out/sim-$set.xml"
done
for scenario in $scenarios; do
  for set in $sources; do
    campaign_sim "$scenario-$set" --config "$out/sim-$set.xml" --scenario "$scenario" \
      --runs "$runs" --seed "$seed" --jobs "$jobs"
  done
done
campaign_table "$out" "$runs" "$seed" "$sources" $scenarios <<'PY'
import sys
from campaign import header, load, missing_row, number, row, seeds, stats
out, runs, seed, sources, scenarios = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split(), sys.argv[5:]
def pct(f, key):
    return "–" if f.get(key) is None else "%.0f" % (100 * f[key])
columns = ("scenario", "sources", "runs", "flown", "aborted safely", "unsafe",
           "rms mean / p95 / max (m)", "max error mean / p95 / max (m)", "min clearance (m)",
           "vision / laser / sonar / none (% of ticks)", "max tilt (°)")
header(*columns)
for scenario in scenarios:
    for set in sources:
        d, why = load("%s/%s-%s.json" % (out, scenario, set))
        if d is None:
            missing_row(len(columns), scenario, set, "–", reason=why)
            continue
        f = d.get("follow") or {}
        row(scenario, set, d["runs"], d["reached"], d["aborted_safely"], d["unsafe"],
            stats(f.get("rms_m")), stats(f.get("max_m")),
            number(f.get("min_clearance_m"), "%.2f"),
            " / ".join(pct(f, k) for k in ("vision", "laser", "sonar", "none")),
            number(d.get("max_tilt_deg")))
print("\n%s, our FC model (config/sim.xml); rms and max over the follow ticks after the first 3 s "
      "of each run that followed; source fractions: the mean over those runs." %
      seeds(seed, runs))
PY
