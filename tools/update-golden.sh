#!/usr/bin/env bash
# Rewrites tests/data/golden/sample-replay.decisions.jsonl, the golden file of the replay
# regression test (app.Replay.ReproducesTheGoldenDecisions): what the loop decides when it
# replays the sample flight through config/replay.xml. Run it when a change of the loop's
# decisions is intended, and review the diff. Uses build/ or $VTOL_BUILD_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${VTOL_BUILD_DIR:-build}
if [[ -z ${VTOL_BUILD_DIR:-} ]]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build -j"$(nproc)" --target vtolpilot
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$build/vtolpilot" replay --config config/replay.xml --flight tests/data/flights/sample \
  --out "$out/replay" >/dev/null
mkdir -p tests/data/golden
cp "$out/replay/decisions.jsonl" tests/data/golden/sample-replay.decisions.jsonl
echo "updated tests/data/golden/sample-replay.decisions.jsonl ($(wc -l <"$out/replay/decisions.jsonl") lines)"
