#!/usr/bin/env bash
# Regenerates tests/data/flights/sample, the recorded flight that config/replay.xml, the demo
# and the replay regression tests use: synth-flight renders a scripted descent's raw sensor
# streams into build/synth, then `vtolpilot record` runs the loop over them (config/synth.xml)
# and records the flight directory exactly as it would on the vehicle.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target vtolpilot synth-flight
build/synth-flight --out build/synth
rm -rf tests/data/flights/sample
build/vtolpilot record --config config/synth.xml --out tests/data/flights/sample
du -sh tests/data/flights/sample
# The replay of the new sample is the regression test's golden file.
tools/update-golden.sh
