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
runs=20 seed=7000 jobs=2 build=build out=out/follow-campaign
scenarios="follow-hills follow-hills-slow follow-low follow-step follow-slope follow-featureless follow-high"
sources="fused vision laser"
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --scenarios) scenarios=$2; shift 2 ;;
    --sources) sources=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) sed -n '2,13p' "$0"; exit 2 ;;
  esac
done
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
    name=$scenario-$set
    echo "== $name: $runs runs from seed $seed" >&2
    "$build/vtolpilot" sim --config "$out/sim-$set.xml" --scenario "$scenario" --runs "$runs" \
      --seed "$seed" --jobs "$jobs" --json --out "$out/$name" >"$out/$name.json" || true  # unsafe exits 1
  done
done
/usr/bin/python3 - "$out" "$runs" "$seed" "$sources" $scenarios <<'PY' | tee "$out/table.md"
import json, sys
out, runs, seed, sources, scenarios = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split(), sys.argv[5:]
def stats(s):
    if not s or s.get("n", 0) == 0 or s.get("mean") is None:
        return "–"
    return "%.3f / %.3f / %.3f" % (s["mean"], s["p95"], s["max"])
def pct(f, key):
    v = f.get(key)
    return "–" if v is None else "%.0f" % (100 * v)
print("| scenario | sources | runs | flown | aborted safely | unsafe | rms mean / p95 / max (m) | "
      "max error mean / p95 / max (m) | min clearance (m) | vision / laser / sonar / none (% of ticks) "
      "| max tilt (°) |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for scenario in scenarios:
    for set in sources:
        path = "%s/%s-%s.json" % (out, scenario, set)
        try:
            d = json.load(open(path))
        except Exception as e:
            print("| %s | %s | – | (no summary: %s) | | | | | | | |" % (scenario, set, e))
            continue
        f = d.get("follow") or {}
        clearance = f.get("min_clearance_m")
        print("| %s | %s | %d | %d | %d | %d | %s | %s | %s | %s / %s / %s / %s | %.1f |" % (
            scenario, set, d["runs"], d["reached"], d["aborted_safely"], d["unsafe"],
            stats(f.get("rms_m")), stats(f.get("max_m")),
            "–" if clearance is None else "%.2f" % clearance,
            pct(f, "vision"), pct(f, "laser"), pct(f, "sonar"), pct(f, "none"),
            d.get("max_tilt_deg") or 0.0))
print("\nSeeds %s–%d, our FC model (config/sim.xml); rms and max over the follow ticks after the "
      "first 3 s of each run that followed; source fractions: the mean over those runs." %
      (seed, int(seed) + int(runs) - 1))
PY
