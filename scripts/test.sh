#!/usr/bin/env bash
# The one test command: every Rust test (cargo test --release --workspace) and the
# Python package's tests (pytest on crates/vbi-py/tests against the package built by
# maturin into a virtual environment under the cargo target directory; dask.distributed
# for vbi.distributed's tests on a local cluster).
#
# Needs python3 (≥ 3.9, with venv) and the network to PyPI the first time (maturin,
# numpy, pytest, dask[distributed]); the environment is reused afterwards (remove target/py-venv to start
# afresh). VBI_PYTHON chooses the interpreter.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
target=${CARGO_TARGET_DIR:-$root/target}
venv=$target/py-venv
python=${VBI_PYTHON:-python3}

if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
if ! "$venv/bin/python" -c "import maturin, numpy, pytest, dask.distributed" 2>/dev/null; then
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "maturin>=1.5,<2" numpy pytest "dask[distributed]"
fi

echo "== cargo test --release --workspace"
cargo test --release --workspace

echo "== cargo build --release -p vbi-cli (the CLI the Python results are compared with)"
cargo build --release -p vbi-cli

echo "== maturin develop --release (crates/vbi-py)"
(
    cd crates/vbi-py
    VIRTUAL_ENV=$venv PATH="$venv/bin:$PATH" CARGO_TARGET_DIR=$target \
        "$venv/bin/maturin" develop --release --quiet
)

echo "== pytest crates/vbi-py/tests"
# The CLI the Python results are compared with (built by cargo test above).
export VBI_CLI=$target/release/vbi
set +e
"$venv/bin/python" -m pytest -q crates/vbi-py/tests
status=$?
set -e
if [ "$status" -eq 5 ]; then
    echo "pytest collected no tests: failing" >&2
    exit 1
fi
exit "$status"
