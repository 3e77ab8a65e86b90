#!/usr/bin/env bash
# Second README command: build and run the whole test suite (unit + regression), ctest summary last.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_dependencies.sh
bash scripts/build.sh
ctest --test-dir build -j "$(nproc)" --output-on-failure
