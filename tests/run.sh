#!/usr/bin/env bash
# Runs every test of the project: the Rust workspace (unit tests, doctests, the
# FMU through its C ABI, the command line as a process) and the FMPy tests of
# the packed FMU and of the FMU in other importers (libcosim, Ecos,
# fmu-manipulation-toolbox). Installs them and pytest into .venv on first use.
set -euo pipefail
cd "$(dirname "$0")/.."

# System tools the tests drive: headless Chromium (the animation page's browser
# test), valgrind (memcheck of the FMU) and oneTBB's runtime libtbb.so.12, which
# Ecos's native library links to. Installed with apt-get when missing.
missing=()
command -v chromium >/dev/null || missing+=(chromium)
command -v valgrind >/dev/null || missing+=(valgrind)
/sbin/ldconfig -p 2>/dev/null | grep -q 'libtbb\.so\.12 ' || missing+=(libtbb12)
if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        echo "== installing ${missing[*]}"
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
    else
        echo "missing: ${missing[*]} (install them, e.g. sudo apt-get install ${missing[*]})" >&2
        exit 1
    fi
fi

# The importers (FMPy, libcosim's libcosimpy, Ecos's ecospy,
# fmu-manipulation-toolbox), pytest, SciPy (the independent integrator the
# five-state FMU is checked against), pandas (the Python package's logs from
# a DataFrame) and maturin (docs/python.md's `maturin build`) install in the
# background while cargo builds and tests.
venv="${FURUTA_VENV:-.venv}"
install_pid=
if ! "$venv/bin/python" -c 'import fmpy, pytest, libcosimpy, ecospy, fmu_manipulation_toolbox, scipy, pandas' 2>/dev/null ||
    ! [ -x "$venv/bin/maturin" ]; then
    echo "== installing FMPy, libcosimpy, ecospy, fmu-manipulation-toolbox, pytest, SciPy, pandas and maturin into $venv (in the background)"
    (python3 -m venv "$venv" &&
        "$venv/bin/pip" install --quiet --disable-pip-version-check 'fmpy==0.3.32' 'libcosimpy==0.0.6' \
            'ecospy==0.7.2' 'fmu-manipulation-toolbox==2.0' 'pytest>=8' 'scipy>=1.11' 'pandas>=1.5' 'maturin>=1.5,<2') &
    install_pid=$!
fi

echo "== cargo test (release)"
cargo_status=0
cargo test --release --workspace --no-fail-fast || cargo_status=$?

if [ -n "$install_pid" ]; then
    wait "$install_pid" || { echo "installing the importers and pytest into $venv failed" >&2; exit 1; }
fi
[ "$cargo_status" = 0 ] || exit "$cargo_status"

# The Python package builds (`pip install ./python`: maturin compiles the extension and its
# crates in target/python, apart from the workspace's artifacts, whose FMU library file it would
# otherwise overwrite) while the FMPy tests, mostly one core's work, run.
echo "== building the Python package (pip install ./python, in the background)"
package_start=$(date +%s)
CARGO_TARGET_DIR="$PWD/target/python" "$venv/bin/pip" install --quiet --disable-pip-version-check ./python \
    >target/python-install.log 2>&1 &
package_pid=$!

echo "== FMPy and importer tests"
mkdir -p target/fmpy
# The program and FMU library that `cargo test` built and tested (`cargo run`
# would build them again with the features of the program alone).
target/release/furuta fmu -o target/fmpy/Furuta.fmu
FURUTA_FMU="$PWD/target/fmpy/Furuta.fmu" FURUTA_BIN="$PWD/target/release/furuta" \
    FURUTA_CLI="$(printf '%q' "$PWD/target/release/furuta")" \
    "$venv/bin/python" -m pytest -q tests/fmpy

echo "== the Python package's tests"
wait "$package_pid" || { cat target/python-install.log >&2; echo "pip install ./python failed" >&2; exit 1; }
echo "pip install ./python took $(($(date +%s) - package_start)) s"
FURUTA_CLI="$(printf '%q' "$PWD/target/release/furuta")" "$venv/bin/python" -m pytest -q tests/python

echo "== the documentation's commands (README.md, docs/, resources/rigs/README.md, the examples' headers)"
# The test binary `cargo test` built; the Python blocks and examples need the venv, ready now. The
# commands' `pip install ./python` and `maturin build` reuse target/python's build, the benchmarks
# the workspace's target (tests/cli/docs_commands.rs).
FURUTA_PYTHON="$(cd "$venv" && pwd)/bin/python" cargo test --release --workspace --test cli docs_ -- --include-ignored
