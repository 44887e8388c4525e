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

# FMPy and pytest install in the background while cargo builds and tests.
venv="${FURUTA_VENV:-.venv}"
install_pid=
if ! "$venv/bin/python" -c 'import fmpy, pytest' 2>/dev/null; then
    echo "== installing FMPy and pytest into $venv (in the background)"
    (python3 -m venv "$venv" &&
        "$venv/bin/pip" install --quiet --disable-pip-version-check 'fmpy==0.3.32' 'pytest>=8') &
    install_pid=$!
fi

echo "== cargo test (release)"
cargo_status=0
cargo test --release --workspace --no-fail-fast || cargo_status=$?

if [ -n "$install_pid" ]; then
    wait "$install_pid" || { echo "installing FMPy and pytest into $venv failed" >&2; exit 1; }
fi
[ "$cargo_status" = 0 ] || exit "$cargo_status"

echo "== FMPy tests"
mkdir -p target/fmpy
# The program and FMU library that `cargo test` built and tested (`cargo run`
# would build them again with the features of the program alone).
target/release/furuta fmu -o target/fmpy/Furuta.fmu
FURUTA_FMU="$PWD/target/fmpy/Furuta.fmu" FURUTA_BIN="$PWD/target/release/furuta" \
    FURUTA_CLI="$(printf '%q' "$PWD/target/release/furuta")" \
    "$venv/bin/python" -m pytest -q tests/fmpy
