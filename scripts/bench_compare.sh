#!/usr/bin/env bash
# Engine speed of another revision against this tree, measured the same way and interleaved.
#
#   scripts/bench_compare.sh [REV] [-- BENCH OPTIONS...]
#
# Builds REV (default: main when it differs from HEAD, else HEAD~1) in a temporary git worktree,
# builds this tree, then runs `bafflebench bench` of both alternately, REPEAT times for every
# thread count in THREADS, with the same options (e.g. `--from packing.csv --young 5e7 --skin 0.4
# --speed 4 --ledger`; options REV's bench does not know are an error there, so compare like with
# like). Prints the median particle-steps/s (wall clock and per CPU second) of both and their
# ratio (this tree / REV). Interleaving spreads the load of other work on the machine over both;
# the bench warns when the machine is busy.
#
# Environment: THREADS (default "1 2"), REPEAT (default 3), BUILD (this tree's build folder,
# default build), KEEP=1 keeps the temporary worktree.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
rev=""
if [[ $# -gt 0 && $1 != "--" ]]; then
    rev=$1
    shift
fi
[[ $# -gt 0 && $1 == "--" ]] && shift
bench_opts=("$@")
if [[ -z $rev ]]; then
    if git rev-parse -q --verify main >/dev/null && [[ $(git rev-parse main) != $(git rev-parse HEAD) ]]; then
        rev=main
    else
        rev=HEAD~1
    fi
fi
sha=$(git rev-parse --verify "$rev^{commit}") || { echo "bench_compare: no revision '$rev'" >&2; exit 2; }
threads=${THREADS:-1 2}
repeat=${REPEAT:-3}
build=${BUILD:-build}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/bench_compare.XXXXXX")
cleanup() {
    if [[ ${KEEP:-0} != 1 ]]; then
        git worktree remove --force "$tmp/src" >/dev/null 2>&1 || true
        rm -rf "$tmp"
    fi
}
trap cleanup EXIT

echo "bench_compare: building $rev (${sha:0:10}) in $tmp/src" >&2
git worktree add --detach "$tmp/src" "$sha" >/dev/null 2>&1
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$tmp/src" -B "$tmp/src/build" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >"$tmp/configure.log" 2>&1 ||
    { echo "bench_compare: configuring $rev failed ($tmp/configure.log)" >&2; KEEP=1; exit 1; }
cmake --build "$tmp/src/build" -j "$(nproc)" --target bafflebench >"$tmp/build.log" 2>&1 ||
    { echo "bench_compare: building $rev failed ($tmp/build.log)" >&2; KEEP=1; exit 1; }
echo "bench_compare: building this tree ($build)" >&2
cmake --build "$build" -j "$(nproc)" --target bafflebench >"$tmp/build_here.log" 2>&1 ||
    { echo "bench_compare: building this tree failed ($tmp/build_here.log)" >&2; KEEP=1; exit 1; }
old_bin="$tmp/src/build/experiments/bafflebench"
new_bin="$build/experiments/bafflebench"

# One bench run: prints "wall_rate cpu_rate busy".
run() {
    local bin=$1 t=$2
    "$bin" bench --threads "$t" --json "${bench_opts[@]}" 2>/dev/null | python3 -c '
import json, sys
d = json.load(sys.stdin)
print(d["particle_steps_per_s"], d.get("particle_steps_per_cpu_s", 0), int(bool(d.get("busy", False))))'
}

median() { python3 -c 'import statistics, sys; print(statistics.median(float(x) for x in sys.argv[1:]))' "$@"; }

printf '%-8s %-6s %14s %14s %8s %14s %14s %8s %s\n' threads runs "$rev ps/s" "this ps/s" ratio \
    "$rev ps/cpu-s" "this ps/cpu-s" ratio busy
for t in $threads; do
    ow=() oc=() nw=() nc=() busy=0
    for ((k = 0; k < repeat; k++)); do
        read -r w c b < <(run "$old_bin" "$t") || { echo "bench_compare: $rev's bench failed" >&2; exit 1; }
        ow+=("$w"); oc+=("$c"); busy=$((busy + b))
        read -r w c b < <(run "$new_bin" "$t") || { echo "bench_compare: this tree's bench failed" >&2; exit 1; }
        nw+=("$w"); nc+=("$c"); busy=$((busy + b))
    done
    mow=$(median "${ow[@]}"); mnw=$(median "${nw[@]}")
    moc=$(median "${oc[@]}"); mnc=$(median "${nc[@]}")
    python3 -c '
import sys
t, n, ow, nw, oc, nc, busy = sys.argv[1:]
ow, nw, oc, nc = map(float, (ow, nw, oc, nc))
print(f"{t:<8} {n:<6} {ow:14.4g} {nw:14.4g} {nw / ow:8.3f} {oc:14.4g} {nc:14.4g} {nc / oc:8.3f} "
      f"{busy}/{2 * int(n)} runs on a busy machine")' "$t" "$repeat" "$mow" "$mnw" "$moc" "$mnc" "$busy"
done
