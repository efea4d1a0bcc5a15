#!/usr/bin/env bash
# Set-up, then the main job: the most complete pipeline earol has today.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
out=${1:-demo_out}
mkdir -p "$out"
if build/bin/earol --help | grep -q '^ *sim'; then
  # benchmarks/RESULTS.md lists the outcome of every seed. A failed
  # mission still writes all outputs; the exit code says whether it succeeded.
  build/bin/earol sim --world maze --mission explore --seed 1 --out "$out" || code=$?
else
  # Until the closed-loop flight lands: validate the platform and walk through the core types.
  build/bin/earol config check config/platform.yaml
  build/bin/example_trajectory
fi
echo "demo: outputs in $out/"
exit "${code:-0}"
