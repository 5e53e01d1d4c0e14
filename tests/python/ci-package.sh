#!/usr/bin/env bash
# The Python package in CI: a fresh virtual environment, `pip install ./python` (maturin builds
# the extension into the workspace's target directory, reusing the release build of the
# dependencies), the package's tests against the canopy binary, then the tutorial notebook
# executed end to end (nbclient), failing on any error. Usage: tests/python/ci-package.sh CANOPY
# Ends with one line `python: N passed, M failed` that .ci/run adds to its count.
set -uo pipefail
canopy=$(realpath "$1")
cd "$(dirname "$0")/../.."
venv=$(mktemp -d /tmp/canopy-venv.XXXXXX)
trap 'rm -rf "$venv"' EXIT
passed=0
failed=0
step() { # name, command...
  local name=$1
  shift
  if "$@"; then
    passed=$((passed + 1))
    echo "python: $name: ok"
  else
    failed=$((failed + 1))
    echo "python: $name: FAILED"
  fi
}
finish() {
  echo "python: $passed passed, $failed failed"
  [ "$failed" -eq 0 ]
  exit
}
python3 -m venv "$venv" || { failed=1; finish; }
py="$venv/bin/python"
install_tools() {
  "$py" -m pip install --quiet --disable-pip-version-check 'maturin>=1.5,<2' pytest 'pyarrow>=14' \
    pandas matplotlib nbclient nbformat ipykernel
}
step "tools from PyPI (maturin, pytest, pandas, matplotlib, nbclient, ipykernel)" install_tools
start=$(date +%s)
step "pip install ./python" "$py" -m pip install --quiet --disable-pip-version-check ./python
echo "python: the package built and installed in $(($(date +%s) - start)) s"
# the package's tests, run from outside the source tree so `import canopy` is the installed one
log=$(mktemp)
(cd /tmp && CANOPY_BIN="$canopy" "$py" -m pytest -q -p no:cacheprovider \
  "$OLDPWD/tests/python/test_package.py" 2>&1) | tee "$log"
tests=${PIPESTATUS[0]}
read -r p f < <(awk '/ passed| failed/ && /in [0-9.]+s/ { for (i = 1; i < NF; i++) { if ($(i+1) ~ /^passed/) p = $i; if ($(i+1) ~ /^failed/) f = $i } } END { print p + 0, f + 0 }' "$log")
rm -f "$log"
passed=$((passed + p))
failed=$((failed + f))
if [ "$tests" -ne 0 ] && [ "$f" -eq 0 ]; then failed=$((failed + 1)); fi
if [ "$p" -eq 0 ]; then echo "python: pytest ran no test"; failed=$((failed + 1)); fi
# the tutorial notebook, every cell, from the repository root
nb_out=$(mktemp --suffix .ipynb)
step "notebook examples/notebooks/python-tutorial.ipynb" \
  timeout 900 "$py" tests/python/run_notebook.py examples/notebooks/python-tutorial.ipynb "$nb_out"
rm -f "$nb_out"
rm -rf out/notebook
finish
