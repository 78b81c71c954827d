#!/usr/bin/env bash
# The Python module's test suite under GCC's AddressSanitizer and UndefinedBehaviorSanitizer
# (issue 17; docs/reliability.md, "Sanitizers"). Not part of .ci/run: the module and the CLI are
# built a second time for it (about 10 minutes on 2 cores).
#
#   bash tools/python-asan.sh [build-folder]      (default: build-pyasan)
#
# Debian's interpreter is not instrumented, so the sanitizer runtimes are preloaded into it.
# Any ASan or UBSan report fails the run. Leak checking is on; CPython itself does not free
# everything at exit, so a leak fails the run only when its allocation stack passes through the
# module (_tricept*.so) or the CLI (tricept-unc, which some tests run): the leaks of the interpreter alone are counted and listed, not failed.
# Exit 0 when clean, 1 otherwise; the reports are in <build-folder>/asan-logs/.
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath -m "${1:-build-pyasan}")
python=/usr/bin/python3
san="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O1 -DTRICEPT_COMPILED_FLAGS=-O2 \
  -DCMAKE_CXX_FLAGS="$san" -DTRICEPT_BUILD_BENCH=OFF -DTRICEPT_BUILD_HEADER_ONLY_TESTS=OFF \
  -DTRICEPT_BUILD_PYTHON=ON -DPython_EXECUTABLE=$python > "$build.configure.log"
cmake --build "$build" -j2 --target tricept_python tricept-unc
logs="$build/asan-logs"
rm -rf "$logs" && mkdir -p "$logs"
preload="$(g++ -print-file-name=libasan.so) $(g++ -print-file-name=libubsan.so)"
status=0
# The reports go to files (pytest's capture would swallow them on stderr), one per process.
# exitcode=0: a process with leaks keeps its own exit code (the example's tests check it, and
# every interpreter leaks); an error still halts the process at once, and its report fails
# this script below.
LD_PRELOAD="$preload" ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:exitcode=0:log_path=$logs/asan \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:exitcode=0:log_path=$logs/ubsan \
  MPLBACKEND=Agg PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$build/python" TRICEPT_CLI="$build/tricept-unc" TRICEPT_DATA="$PWD/data" \
  $python -m pytest -p no:cacheprovider -q tests/python || status=$?
shopt -s nullglob
errors=0 ours=0 theirs=0
for f in "$logs"/*; do
  # One file per process (the interpreter, and each tricept-unc the tests start).
  if grep -q "ERROR: AddressSanitizer\|runtime error:" "$f"; then
    echo "python-asan: a sanitizer error: $f" >&2; errors=$((errors + 1))
  fi
  # LeakSanitizer: blocks of "Direct/Indirect leak of N byte(s)" each followed by its stack.
  n_ours=$(awk '/leak of/ {if (block ~ /_tricept|tricept-unc/) n++; block=""} {block = block $0} END {if (block ~ /_tricept|tricept-unc/) n++; print n+0}' "$f")
  n_all=$(grep -c "leak of" "$f" || true)
  ours=$((ours + n_ours)); theirs=$((theirs + n_all - n_ours))
done
echo "python-asan: pytest exit $status; sanitizer errors: $errors; leaks through the module: $ours; leaks of the interpreter alone: $theirs"
[ "$status" -eq 0 ] && [ "$errors" -eq 0 ] && [ "$ours" -eq 0 ]
