#!/usr/bin/env bash
# The Python bindings (crates/hmem-py) from a clean clone: a venv under
# target/py-venv with the machine's python3, the pinned tools of python/requirements-ci.txt,
# the `hmem` command (the tests compare against it), the hmem wheel built by maturin and
# installed into the venv, then pytest on python/tests. Exits non-zero on any failure,
# "no tests collected" (pytest exit 5) included.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
venv=$root/target/py-venv
python=${PYTHON:-python3}

if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r python/requirements-ci.txt

cargo build --release -p hmem-cli

wheels=$root/target/py-wheels
rm -rf "$wheels"
(cd crates/hmem-py && VIRTUAL_ENV=$venv "$venv/bin/maturin" build --release --interpreter "$venv/bin/python" --out "$wheels")
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$wheels"/hmem-*.whl

status=0
HMEM_CLI=$root/target/release/hmem "$venv/bin/python" -m pytest python/tests -ra || status=$?
if [ "$status" -eq 5 ]; then
    echo "python/ci.sh: pytest collected no tests" >&2
    exit 1
fi
exit "$status"
