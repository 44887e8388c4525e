#!/usr/bin/env bash
# Runs every test of the project: the Rust workspace (unit tests, doctests, the
# FMU through its C ABI, the command line as a process) and the FMPy tests of
# the packed FMU. Installs FMPy and pytest into .venv on first use.
set -euo pipefail
cd "$(dirname "$0")/.."

# System tools the tests drive: headless Chromium (the animation page's browser
# test) and valgrind (memcheck of the FMU). Installed with apt-get when missing.
missing=()
command -v chromium >/dev/null || missing+=(chromium)
command -v valgrind >/dev/null || missing+=(valgrind)
if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        echo "== installing ${missing[*]}"
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
    else
        echo "missing: ${missing[*]} (install them, e.g. sudo apt-get install ${missing[*]})" >&2
        exit 1
    fi
fi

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
