#!/usr/bin/env bash
# Sets up and runs the main job on its built-in default: installs the dependencies, builds
# Release, and flies one simulated landing (config/sim.xml, scenario "landing", seed 1): the real
# loop and state machines against the simulated vehicle, flight controller, camera and sonars.
# Prints the loop's state changes, the run's judgement and the summary; outputs in build/demo.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DVTOL_WERROR=ON
cmake --build build -j"$(nproc)" --target vtolpilot
rm -rf build/demo
echo "== vtolpilot sim: one landing from 5 m, up to 2 m off the pad (GPS error), seed 1"
echo "   state changes are logged as [run 1] time event; then the judgement and the summary"
build/vtolpilot sim --config config/sim.xml --scenario landing --runs 1 --seed 1 --verbose \
  --out build/demo
echo "== outputs in build/demo: $(ls build/demo | tr '\n' ' ')"
echo "   (replay the recorded flight: build/vtolpilot replay --config config/replay.xml --flight build/demo/flights/run_000)"
