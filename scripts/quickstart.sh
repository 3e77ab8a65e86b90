#!/usr/bin/env bash
# First README command: install what is missing, build (Release), run the default scene.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_dependencies.sh
bash scripts/build.sh
./build/bin/sphfem cases/paper_penetration/hybrid.prm
echo "sphfem: results in output/paper_penetration_hybrid/ (summary.json, pictures/*.png, hybrid.pvd with particles and mesh for ParaView)"
