#!/usr/bin/env bash
# Re-records examples/firmware/data/sips.bin: the virtual Pioneer 3-DX driven
# by the host loop along the firmware's circle (tests/tests/firmware_follower.rs).
set -euo pipefail
cd "$(dirname "$0")/.."
BLESS_SIPS=1 cargo test -q -p fuzzy-tests --test firmware_follower -- recorded_stream_is_current --nocapture
git status --short examples/firmware/data
