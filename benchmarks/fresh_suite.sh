#!/usr/bin/env bash
# The default suite as a newcomer meets it (docs/performance.md, "The default suite and the
# slow tier"): a fresh clone of REV and a fresh virtual environment with the README's
# `pip install -e '.[test]'`, then `pytest` three times, the Taichi and slab caches empty
# before the first (cold) and kept for the next two (warm). Each pass's log, junit file
# and `/usr/bin/time -v` report go to WORK; WORK/summary.txt holds the three wall times.
# Usage: bash benchmarks/fresh_suite.sh [REV (default HEAD)] [WORK (default a new temp dir)]
# FRESH_PASSES="cold" runs the first pass alone (default "cold warm1 warm2").
set -u
repo="$(cd "$(dirname "$0")/.." && pwd)"
rev="${1:-HEAD}"
work="${2:-$(mktemp -d)}"
if [ -e "$work/clone" ]; then echo "fresh_suite: $work/clone exists; give an empty WORK" >&2; exit 2; fi
mkdir -p "$work"
git clone -q "$repo" "$work/clone" && cd "$work/clone" && git checkout -q "$rev" || exit 2
echo "commit $(git rev-parse --short HEAD), $(nproc) cores, $(date -u +%FT%TZ)" > "$work/summary.txt"
python3 -m venv "$work/venv" && . "$work/venv/bin/activate"
python -m pip install --quiet --upgrade pip
pip install --quiet -e '.[test]' > "$work/install.log" 2>&1 || { echo "install failed: $work/install.log" >&2; exit 1; }
export TI_OFFLINE_CACHE_FILE_PATH="$work/ticache" TAICHI_ADHESION_CACHE="$work/slab"
for pass in ${FRESH_PASSES:-cold warm1 warm2}; do
  echo "fresh_suite: $pass pass ($(date -u +%TZ)) ..." >&2
  /usr/bin/time -v pytest -p no:cacheprovider --durations=25 --junitxml="$work/$pass.xml" \
    > "$work/$pass.log" 2>&1
  echo "$pass rc=$? $(grep -E '^=+ .* in [0-9.]+s' "$work/$pass.log" | tail -1)" \
       "| $(grep 'Elapsed (wall' "$work/$pass.log" | sed 's/^[[:space:]]*//')" >> "$work/summary.txt"
done
cat "$work/summary.txt"
echo "the 25 longest: python benchmarks/suite_compare.py --longest 25 $work/cold.xml $work/warm1.xml $work/warm2.xml"
