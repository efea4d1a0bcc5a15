#!/usr/bin/env bash
# Set-up, then every test through ctest. Real recorded data is read from EAROL_DATA_DIR
# (tests that need it are skipped, saying so, when it is unset).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
cd build
ctest --output-on-failure -j "${EAROL_JOBS:-$(nproc)}" "$@"
