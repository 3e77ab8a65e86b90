#!/usr/bin/env bash
# First README command: install what is missing, build (Release), run the default scene.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_dependencies.sh
bash scripts/build.sh
./build/bin/sphfem cases/sod/sod_1d.prm
echo "sphfem: results in output/sod_1d/ (summary.json, particles.pvd for ParaView)"
