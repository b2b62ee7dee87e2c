#!/bin/sh
# A fixed-budget coverage-guided fuzz run of uuvkit's loaders and readers (scene, vehicle, path,
# params, terrain, mesh, current and mission files).
#   fuzz/run.sh [SECONDS]        (default 30; at most 60 in CI)
# Needs atheris (pip install "atheris>=2.3"). New interesting inputs go to a temporary folder;
# a crash is written to fuzz/crashes/ (keep it: tests/hardening/test_fuzz_crashes.py replays
# every file there) and the script exits non-zero.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
seconds=${1:-30}
python=${PYTHON:-$here/../.venv/bin/python}
[ -x "$python" ] || python=python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir "$work/corpus" "$work/tmp"
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-$here/../.cache/numba}
export UUVKIT_FUZZ_TMP="$work/tmp"
"$python" "$here/fuzz_loaders.py" "$work/corpus" "$here/corpus" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -artifact_prefix="$here/crashes/" -print_final_stats=1
