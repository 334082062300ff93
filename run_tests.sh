#!/usr/bin/env bash
# Builds railcosim and runs the whole test suite (unit tests, validation against EN 50318 and the
# closed forms, malformed-input corpus). Run `bash setup.sh` once before on a fresh machine.
set -euo pipefail
cd "$(dirname "$0")"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2 "$@"
