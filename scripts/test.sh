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
# Run from tests/ so `import sesp` finds the installed wheel, not the source tree.
python3 -m pytest -q -p no:cacheprovider tests
