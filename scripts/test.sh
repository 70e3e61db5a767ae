#!/usr/bin/env bash
# The whole test suite: the Release build's tests, the Python module's and the batch driver's (pytest), then
# the I/O tests under AddressSanitizer + UBSan.
# Exits non-zero when any test fails. Tests that need ../shared/data skip with a message when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
status=0
bash scripts/build.sh
(cd build && ctest --output-on-failure --parallel "$(nproc)") || status=1
# The Python module's tests, with the interpreter it was built for (build/python/interpreter).
if [ -f build/python/interpreter ]; then
  PYTHONPATH=build/python "$(cat build/python/interpreter)" -m pytest -q -rs -p no:cacheprovider python/tests || status=1
else
  echo "test.sh: the Python module was not built (pybind11-dev, python3-numpy missing?)"; status=1
fi
# indoormap batch end to end (batch/tests): Debian's python3, where python3-distributed is, unless $INDOORMAP_PYTHON.
"${INDOORMAP_PYTHON:-/usr/bin/python3}" -m pytest -q -p no:cacheprovider batch/tests || status=1
bash scripts/build.sh --asan
(cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --output-on-failure --parallel "$(nproc)") || status=1
if [ $status -ne 0 ]; then echo "test.sh: FAILED"; else echo "test.sh: all tests passed"; fi
exit $status
