#!/usr/bin/env bash
# The localisation figures of issue 15: a Monte-Carlo of the simulator, then `vtolpilot evaluate`
# on every run — the daemon's pad-relative position estimate, its height above the ground and,
# when it follows the terrain, the follower's height above the terrain against the world's
# truth — pooled over the runs.
#
#   tools/evaluate-campaign.sh [--scenarios "landing landing-gusts"] [--runs N] [--seed K]
#                              [--fc model|px4-sitl] [--jobs J] [--build DIR] [--out DIR]
#                              [--config FILE] (default config/sim.xml)
#                              [--no-fly]   (evaluate OUT's runs again without flying them)
#
# Writes OUT/<scenario>/ (the `vtolpilot sim --out` directory, its runs evaluated into
# eval/run_NNN-{pad,height,terrain}/) and OUT/table.md, and prints the table. Pooled over the runs:
# RMSE = sqrt(sum SSE / sum n), mean weighted by n, max of the maxima, p95 of the per-run RMSEs.
# Default: landing, 20 runs from seed 4000, the model, --jobs 2, build/, out/evaluate-campaign.
set -euo pipefail
cd "$(dirname "$0")/.."
. tools/lib/campaign.sh
runs=20 seed=4000 fc=model build=build out=out/evaluate-campaign jobs=2 no_fly=0 config=config/sim.xml
scenarios="landing"
campaign_parse "runs seed fc build out scenarios jobs flag:no-fly config" 14 "$@"
bin="$build/vtolpilot"
mkdir -p "$out"
for s in $scenarios; do
  dir="$out/$s"
  if [ "$no_fly" = 0 ]; then
    rm -rf "$dir"
    echo "== $s: $runs runs from seed $seed on $fc" >&2
    "$bin" sim --config "$config" --scenario "$s" --runs "$runs" --seed "$seed" --fc "$fc" \
      --jobs "$jobs" --json --out "$dir" --record-runs 0 >"$dir.summary.json" 2>"$dir.log" || true
  fi
  rm -rf "$dir/eval"
  mkdir -p "$dir/eval"
  for csv in "$dir"/runs/run_*.csv; do
    run=$(basename "$csv" .csv)
    # The pad estimate and the truth relative to the pad, on the loop's clock (exact pairs).
    "$bin" evaluate --ref "$csv" --ref-select pad --est "$csv" --est-select pad-est \
      --max-diff 0.001 --json --out "$dir/eval/$run-pad" >"$dir/eval/$run-pad.json" ||
      echo '{}' >"$dir/eval/$run-pad.json"
    "$bin" evaluate --ref "$csv" --ref-select height --est "$csv" --est-select height-est \
      --max-diff 0.001 --json --out "$dir/eval/$run-height" >"$dir/eval/$run-height.json" ||
      echo '{}' >"$dir/eval/$run-height.json"
    # Terrain following: the follower's height above the terrain against the true one, both at
    # the true north/east (the area map is over the ground flown). Landings have none: '{}'.
    "$bin" evaluate --ref "$csv" --ref-select terrain --est "$csv" --est-select terrain-est \
      --max-diff 0.001 --cell 5 --json --out "$dir/eval/$run-terrain" >"$dir/eval/$run-terrain.json" \
      2>/dev/null || echo '{}' >"$dir/eval/$run-terrain.json"
  done
done
campaign_table "$out" "$runs" "$seed" "$fc" $scenarios <<'PY'
import glob, json, math, os, sys
out, runs, seed, fc, scenarios = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5:]
from campaign import header
header("scenario", "estimate", "runs", "pairs", "RMSE m", "mean m", "max m", "per-run RMSE p95 m",
       "RPE 1 m RMSE m")
pooled = {}
for s in scenarios:
    rows = 0
    # Terrain following has no pad to land on: its pad-relative estimate is not a figure.
    following = bool(glob.glob(os.path.join(out, s, "eval", "run_*-terrain", "report.json")))
    for what in ("height", "terrain") if following else ("pad", "height", "terrain"):
        reports = []
        for f in sorted(glob.glob(os.path.join(out, s, "eval", f"run_*-{what}.json"))):
            with open(f) as fh:
                text = fh.read().strip()
            r = json.loads(text) if text else {}
            if "ape" in r:
                reports.append(r)
        if not reports:
            # A landing has no terrain estimate and a terrain run no pad estimate: no row.
            if what == "terrain" and rows == 0:
                print(f"| {s} | – | 0 | | | | | | |")
            continue
        rows += 1
        n = sum(r["ape"]["trans_m"]["n"] for r in reports)
        sse = sum(r["ape"]["trans_m"]["sse"] for r in reports)
        mean = sum(r["ape"]["trans_m"]["mean"] * r["ape"]["trans_m"]["n"] for r in reports) / n
        mx = max(r["ape"]["trans_m"]["max"] for r in reports)
        per_run = sorted(r["ape"]["trans_m"]["rmse"] for r in reports)
        p95 = per_run[min(len(per_run) - 1, math.ceil(0.95 * len(per_run)) - 1)]
        rn = sum(r["rpe"]["trans_m"]["n"] for r in reports)
        rsse = sum(r["rpe"]["trans_m"]["sse"] for r in reports)
        rpe = f"{math.sqrt(rsse / rn):.3f}" if rn else "–"
        print(f"| {s} | {what} | {len(reports)} (seeds {seed}–{seed + runs - 1}, {fc}) | {n} | "
              f"{math.sqrt(sse / n):.3f} | {mean:.3f} | {mx:.3f} | {p95:.3f} | {rpe} |")
        pooled[(s, what)] = reports

def pool(items, key):
    cells = {}
    for it in items:
        k = key(it)
        c = cells.setdefault(k, [0, 0.0])
        c[0] += it["trans_m"]["n"]
        c[1] += it["trans_m"]["sse"]
    return cells

# The APE against speed and per area, pooled over the runs (RMSE per bin or cell, count).
for (s, what), reports in pooled.items():
    bins = pool([b for r in reports for b in r["by_speed_m_s"]], lambda b: (b["lo"], b["hi"]))
    row = ", ".join(f"{lo:g}–{hi:g} m/s: {math.sqrt(c[1] / c[0]):.3f} m (n {c[0]})"
                    for (lo, hi), c in sorted(bins.items()))
    print(f"\n{s} {what}, APE by speed: {row}")
for (s, what), reports in pooled.items():
    if what == "height":
        continue
    cell = reports[0]["cell_m"]
    cells = pool([c for r in reports for c in r["grid"]], lambda c: (c["x0_m"], c["y0_m"]))
    xs = sorted({k[0] for k in cells}, reverse=True)
    ys = sorted({k[1] for k in cells})
    where = "relative to the pad" if what == "pad" else "in local NED"
    print(f"\n{s} {what}: APE RMSE (m) and count per {cell:g} m cell of the true position "
          f"{where} (north down the rows, east across)\n")
    print("| north \\ east | " + " | ".join(f"{y:+g}" for y in ys) + " |")
    print("|---" * (len(ys) + 1) + "|")
    for x in xs:
        cols = []
        for y in ys:
            c = cells.get((x, y))
            cols.append(f"{math.sqrt(c[1] / c[0]):.3f} ({c[0]})" if c else "")
        print(f"| {x:+g} | " + " | ".join(cols) + " |")
PY
