#!/usr/bin/env bash
# Runs every test of the project: the Rust workspace (unit tests, doctests, the
# FMU through its C ABI, the command line as a process) and the FMPy tests of
# the packed FMU. Installs FMPy and pytest into .venv on first use.
set -euo pipefail
cd "$(dirname "$0")/.."

venv="${FURUTA_VENV:-.venv}"
if ! "$venv/bin/python" -c 'import fmpy, pytest' 2>/dev/null; then
    echo "== installing FMPy and pytest into $venv"
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check 'fmpy==0.3.32' 'pytest>=8'
fi

echo "== cargo test (release)"
cargo test --release --workspace --no-fail-fast

echo "== FMPy tests"
mkdir -p target/fmpy
cargo run --release --quiet -- fmu -o target/fmpy/Furuta.fmu
FURUTA_FMU="$PWD/target/fmpy/Furuta.fmu" FURUTA_BIN="$PWD/target/release/furuta" \
    "$venv/bin/python" -m pytest -q tests/fmpy
