#!/usr/bin/env bash
# Second README command: builds and runs the test suite, ctest's summaries last.
#  1. the Release build (build/): every test but the long ones (label long: ctest -L long);
#  2. the sanitizer build (build-sanitize/: AddressSanitizer + UndefinedBehaviorSanitizer, the
#     CMake option SPHFEM_SANITIZE): the unit tests of the particle scheme, the materials, the
#     scene reader and the checkpoints (tests/CMakeLists.txt, target sanitize_tests), all but
#     the one that takes minutes there.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_dependencies.sh
bash scripts/build.sh
ctest --test-dir build -j "$(nproc)" --output-on-failure -LE long
[ -f build-sanitize/CMakeCache.txt ] ||
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Release -DSPHFEM_SANITIZE=ON > /dev/null
cmake --build build-sanitize -j "$(nproc)" --target sanitize_tests
# TensileInstability runs 6 s in Release and 335 s under the sanitizers at -O0, the 3D column
# UniaxialStrain 6 s (about 300 s): left out there.
ctest --test-dir build-sanitize -j "$(nproc)" --output-on-failure -L unit -E 'TensileInstability|UniaxialStrain'
