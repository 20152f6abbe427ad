#!/usr/bin/env bash
# Reference bits (CTest `reference_bits`, labels heavy;reference): the engine still makes the
# committed reference's numbers, not only numbers within its noise.
#
#   scripts/reference_bits.sh BUILD_DIR [CASE]
#
# Runs CASE (default mono-d16-a45-baffle: a baffle case with two periods, walls, the periodic
# flume and the outlet, about 40 s on one thread) at the quick fidelity on one thread from an
# empty cache, then `bafflebench reference --compare` against reports/reference, which sets each
# metric of the case against the committed cases.csv at the precision it was written with.
# Exit 0 when every metric of the case is "the same number", 1 otherwise.
#
# A speed-up that keeps the engine's bits (the same operations in the same order) passes; one that
# reorders arithmetic, a build with another compiler, or a changed contact law fails, and with
# them the committed reference must be regenerated (experiments/README.md, "The committed
# reference"). glibc's sin, cos and log pick their code for the CPU (engine/README.md, "Threads
# and determinism"), so on another machine a failure can also be that: not in CI for that reason.
set -euo pipefail
BUILD=$(cd "$1" && pwd)
CASE=${2:-mono-d16-a45-baffle}
SRC=$(cd "$(dirname "$0")/.." && pwd)
BIN=$BUILD/experiments/bafflebench
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
cd "$SRC"
"$BIN" run "$CASE" --fidelity quick --threads 1 --cache "$WORK/cache" --out "$WORK/results" >"$WORK/run.log" 2>&1 ||
    { tail -n 20 "$WORK/run.log"; echo "reference_bits: FAIL: the run of $CASE failed"; exit 1; }
"$BIN" reference --compare --results "$WORK/results" --out reports/reference \
    --json "$WORK/compare.json" >"$WORK/compare.log" 2>&1 ||
    { cat "$WORK/compare.log"; echo "reference_bits: FAIL: reference --compare failed"; exit 1; }
cat "$WORK/compare.log"
# The counts of the comparison, from its JSON (one case compared, every metric "the same").
read -r cases same within outside nj < <(python3 -c '
import json, sys
c = json.load(open(sys.argv[1]))["counts"]
print(c["cases"], c["same"], c["within"], c["outside"], c["not_judged"])' "$WORK/compare.json")
echo "reference_bits: $CASE: $same the same number, $within within the band, $outside outside, $nj not judged"
if [[ $cases != 1 || $same == 0 || $within != 0 || $outside != 0 || $nj != 0 ]]; then
    echo "reference_bits: FAIL: $CASE no longer gives the committed reference's numbers"
    exit 1
fi
echo "reference_bits: PASS"
