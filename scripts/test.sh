#!/usr/bin/env bash
# Installs sesp with its test extras and runs every test: Rust (cargo nextest) then Python (pytest).
# This is the README's test command; .ci/run calls it.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet ".[test]"
cargo fmt --all --check
cargo clippy --workspace --all-targets --quiet -- -D warnings
cargo nextest run --workspace --exclude sesp-py --no-fail-fast
cargo test --doc -p sesp-core --quiet
ruff check python tests scripts
ruff format --check python tests scripts
# Two workers (pytest-xdist): the longest packing (marked `longest`, ~35 min on one core)
# runs on one while the other works through the rest; worksteal rebalances the tail.
python3 -m pytest -q -p no:cacheprovider -n 2 --dist worksteal tests
