#!/usr/bin/env bash
# Sets up and runs the main job on its built-in default: installs the dependencies, builds
# Release, and replays the sample flight through the loop, printing what happened.
# (Once the closed-loop simulator lands, this flies a simulated landing instead.)
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DVTOL_WERROR=ON
cmake --build build -j"$(nproc)" --target vtolpilot
rm -rf build/demo
echo "== vtolpilot replay of tests/data/flights/sample (a recorded descent over the pad)"
echo "   state changes are logged as [time s] event; then the run's summary and stage timings"
build/vtolpilot replay --config config/replay.xml --flight tests/data/flights/sample --out build/demo
echo "== outputs in build/demo: $(ls build/demo | tr '\n' ' ')"
