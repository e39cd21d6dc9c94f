#!/usr/bin/env bash
# The long fuzz run of the five readers (issue 10, point 17): 20 minutes
# in all, 240 s per target, arbitrary bytes and structured mutations of a
# valid file alternating (tests/fuzz_readers.rs). Not run by CI; the suite
# keeps a fixed slice of 300 cases per target.
#
#   bash tests/fuzz.sh            # seed 2026, 240 s per target
#   FUZZ_SEED=7 FUZZ_SECONDS=60 bash tests/fuzz.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export FUZZ_SEED="${FUZZ_SEED:-2026}"
export FUZZ_SECONDS="${FUZZ_SECONDS:-240}"
cargo test --release --test fuzz_readers -- --nocapture --exact no_reader_panics_or_misreports_on_bad_input 2>&1 |
    grep -E '^fuzz |test result|panicked|minimal failing input'
