#!/usr/bin/env bash
# Creates benchmarks/peers/pysph/.venv and installs PySPH 1.0b2 from the package index into it.
# Not part of `cargo test` or CI: run.sh calls it when the environment is missing.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="$here/.venv"
if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c 'import pysph' 2>/dev/null; then
    echo "pysph: environment ready at $venv"
    exit 0
fi
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
# PySPH's build needs these in the environment before it (no build isolation).
"$venv/bin/pip" install --quiet setuptools wheel numpy cython mako cyarray compyle pytools beaker h5py
echo "pysph: compiling PySPH 1.0b2 (a few minutes)"
"$venv/bin/pip" install --quiet --pre --no-build-isolation "pysph==1.0b2"
"$venv/bin/python" -c 'import pysph; print("pysph", pysph.__version__)'
