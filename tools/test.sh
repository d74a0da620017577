#!/usr/bin/env bash
# Sets up and runs every test: installs the dependencies, builds with -Werror, runs ctest, then
# builds again with AddressSanitizer + UndefinedBehaviorSanitizer and runs ctest there too, then
# runs every fuzz target for a few seconds.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
tools/install-deps.sh
# The interop tests (ctest -L interop) fail, not skip, without node-mavlink: never inherit the
# by-hand escape hatch.
unset VTOL_INTEROP_SKIP
export VTOL_NODE_MODULES="$PWD/build/interop/node_modules"

echo "== build (Release, -Werror)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DVTOL_WERROR=ON
cmake --build build -j"$jobs"
echo "== node-mavlink for the interop tests (npm, into build/interop; skipped when present)"
tools/interop/install.sh build/interop || echo "== node-mavlink is missing: the interop tests will fail"
echo "== ctest"
ctest --test-dir build --output-on-failure -j"$jobs"

echo "== build (ASan + UBSan)"
# -g1: line tables for the sanitizers' reports without full debug info, which cost a fifth of
# the compile time and most of the link time of this pass.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 -DVTOL_WERROR=ON \
  -DVTOL_SANITIZE=ON -DVTOL_BUILD_BENCH=OFF
cmake --build build-asan -j"$jobs"
echo "== ctest (sanitizers)"
# The statistical vision sets (hundreds of rendered frames each) and the simulator's closed-loop
# scenarios (thousands of rendered frames each) run in the Release pass above; under the
# sanitizers they would take many minutes and exercise no code path that the other vision tests
# and the one scenario kept here (a camera stall: the whole loop over the simulated world, every
# device, a failsafe) do not; nor does the triangulation over a real tracker's photo-ground
# flight (three minutes under them), whose parts run here in the other triangulation tests.
# The PX4 SITL flights (label px4) are real time: Release only. So is the loop's hour-long soak
# (its bound is on resident memory, which the sanitizers' own shadow memory would swamp).
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j"$jobs" -LE '^px4$' \
  -E '^(vision\.(TrackTriangulatorRendered\.RealTrackerOverPhotoGround|PadDetector\.QualityOnGeneratedFramesMeetsTheTargets|PadOffAxis\..*|FlowTracker\.DescentsFocusOfExpansionAndTimeToContact|OpencvDocAerialPhotos/PhotoGround\.PadIsDetectedAndNothingElseIs/.*)|loop\.LoopSoak\..*|sim\.(Scenario\.(Landing.*|RedDistractors.*|TakeOff.*|PadOccluded.*|SonarFailure.*|SerialLink.*|NoPad.*|Searching.*|OnArduPilot.*|ATakeOff.*|FollowingTheTerrain.*)|SimReplay\..*|ClosedLoopProperty\..*|Scenario\.(TwoSonars.*|GustsAbove.*|ADecoy.*|AGpsGlitch.*|APilotTakeover.*|ARepeatedNavLand.*|Faults.*|SlopedGround.*|ARequestTheVehicle.*)))$'

echo "== fuzz (tools/fuzz.sh: every libFuzzer target for 3 s, clang, ASan + UBSan)"
tools/fuzz.sh 3
