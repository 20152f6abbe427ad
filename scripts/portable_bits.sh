#!/usr/bin/env bash
# Portable bits (CTest `portable_bits`, labels heavy;portable; issue 27, rule 1): a build without
# -march=native gives the same result files as the native build, bit for bit.
#
#   scripts/portable_bits.sh NATIVE_BUILD_DIR [PORTABLE_BUILD_DIR]
#
# Configures (the first time) and builds `bafflebench` in PORTABLE_BUILD_DIR (default:
# NATIVE_BUILD_DIR/portable) from the same source with -DBB_NATIVE=OFF, the native build's
# compiler, launcher (ccache) and build type, then runs the same two deterministic jobs with each
# program on one thread:
#   1. the scene engine/scenes/block_on_incline.json (a small flow on a periodic flume with an
#      outlet; 50,000 steps): the SHA-256 of every dataset's raw bytes (h5dump -b), attributes
#      left out;
#   2. `run mono-d10-a35-baffle --fidelity smoke --skin 0.4` from an empty cache (the packing
#      settled, then the flow into the rows; quick's skin of 0.4 d, with which the neighbour
#      build's candidate runs are long enough for its AVX-512 pair filter, which the portable
#      build has not): the SHA-256 of the settled packing's position and radius datasets, and
#      the results file's `checksum` (FNV-1a over every /timeseries dataset and
#      every /summary value, RESULTS_FORMAT.md). Its wall times and dates differ by nature.
# First, statically: the native program holds no fused multiply-add instruction (objdump -d; x86
# vfmadd/vfmsub/vfnmadd/vfnmsub in every form), which -ffp-contract=off alone does not ensure
# (GCC 12 vectorises std::complex products into vfmaddsub under -march=native).
# Exit 0 when every hash agrees and nothing is fused, 1 (naming what differs) otherwise.
set -euo pipefail
NATIVE=$(cd "$1" && pwd)
PORTABLE=${2:-$NATIVE/portable}
SRC=$(cd "$(dirname "$0")/.." && pwd)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "portable_bits: FAIL: $*"; exit 1; }
for tool in h5dump sha256sum cmake; do
  command -v "$tool" >/dev/null || fail "$tool not found"
done

cache_value() { sed -n "s/^$1:[A-Z]*=//p" "$NATIVE/CMakeCache.txt"; }
grep -q '^BB_NATIVE:BOOL=ON' "$NATIVE/CMakeCache.txt" ||
  fail "$NATIVE is not a native build (BB_NATIVE=ON): nothing to compare against"
cfg=(-DBB_NATIVE=OFF "-DCMAKE_BUILD_TYPE=$(cache_value CMAKE_BUILD_TYPE)"
  "-DCMAKE_CXX_COMPILER=$(cache_value CMAKE_CXX_COMPILER)"
  "-DCMAKE_C_COMPILER=$(cache_value CMAKE_C_COMPILER)")
launcher=$(cache_value CMAKE_CXX_COMPILER_LAUNCHER)
[ -n "$launcher" ] && cfg+=("-DCMAKE_CXX_COMPILER_LAUNCHER=$launcher" "-DCMAKE_C_COMPILER_LAUNCHER=$launcher")
echo "portable build in $PORTABLE (${cfg[*]})"
cmake -S "$SRC" -B "$PORTABLE" "${cfg[@]}" >"$WORK/configure.log" 2>&1 ||
  { tail -n 20 "$WORK/configure.log"; fail "configure"; }
cmake --build "$PORTABLE" --target bafflebench -j "$(nproc 2>/dev/null || echo 2)" \
  >"$WORK/build.log" 2>&1 || { tail -n 30 "$WORK/build.log"; fail "build"; }
grep -q -- '-march=native' "$PORTABLE/compile_commands.json" && fail "the portable build uses -march=native"

status=0
if [ "$(uname -m)" = x86_64 ] && command -v objdump >/dev/null; then
  fused=$(objdump -d --no-show-raw-insn "$NATIVE/experiments/bafflebench" |
    grep -cE '[[:space:]]vf(n)?m(add|sub)' || true)
  if [ "$fused" = 0 ]; then
    echo "native bafflebench: no fused multiply-add instruction"
  else
    echo "native bafflebench: $fused fused multiply-add instructions (objdump -d):"
    objdump -d --no-show-raw-insn -C "$NATIVE/experiments/bafflebench" |
      awk '/^[0-9a-f]+ <.*>:$/ {fn = $0} /[[:space:]]vf(n)?m(add|sub)/ {c[fn]++}
           END {for (f in c) print "  " c[f], f}' | sort -rn | head -n 10
    status=1
  fi
fi

# "PATH SHA-256" for every dataset of an HDF5 file, from its raw bytes.
dataset_hashes() {
  local file=$1 n=0
  h5dump -n "$file" | awk '$1 == "dataset" {print $2}' | while read -r ds; do
    n=$((n + 1))
    h5dump -d "$ds" -b LE -o "$WORK/ds.bin" "$file" >/dev/null
    echo "$ds $(sha256sum <"$WORK/ds.bin" | cut -c1-64)"
  done
}

run_both() {  # LABEL: runs job_LABEL with each program into $WORK/{native,portable}/LABEL
  for side in native portable; do
    local bin=$NATIVE/experiments/bafflebench
    [ "$side" = portable ] && bin=$PORTABLE/experiments/bafflebench
    mkdir -p "$WORK/$side/$1"
    "job_$1" "$bin" "$WORK/$side/$1" >"$WORK/$side/$1.log" 2>&1 ||
      { tail -n 20 "$WORK/$side/$1.log"; fail "$1 with the $side build"; }
  done
}

job_scene() { "$1" scene "$SRC/engine/scenes/block_on_incline.json" --out "$2/out.h5" --threads 1; }
job_run() {
  "$1" run mono-d10-a35-baffle --fidelity smoke --skin 0.4 --threads 1 --out "$2/results" \
    --cache "$2/cache" --no-shared-approach
}

run_both scene
dataset_hashes "$WORK/native/scene/out.h5" >"$WORK/native/scene.sha"
dataset_hashes "$WORK/portable/scene/out.h5" >"$WORK/portable/scene.sha"
[ -s "$WORK/native/scene.sha" ] || fail "no datasets in the scene's output"
if diff "$WORK/native/scene.sha" "$WORK/portable/scene.sha" >"$WORK/scene.diff"; then
  echo "scene block_on_incline: $(wc -l <"$WORK/native/scene.sha") datasets bitwise equal"
else
  echo "scene block_on_incline: datasets differ (native < > portable):"
  cat "$WORK/scene.diff"
  status=1
fi

run_both run
for side in native portable; do
  {
    for pk in "$WORK/$side/run/cache"/packing-*.h5; do dataset_hashes "$pk"; done
    h5dump -a /checksum "$WORK/$side/run/results/mono-d10-a35-baffle.h5" | grep -o '"[0-9a-f]\{16\}"'
  } >"$WORK/$side/run.sha"
done
[ "$(wc -l <"$WORK/native/run.sha")" -ge 3 ] || fail "the smoke run wrote no packing or checksum"
if diff "$WORK/native/run.sha" "$WORK/portable/run.sha" >"$WORK/run.diff"; then
  echo "run mono-d10-a35-baffle (smoke, skin 0.4 d): packing datasets and results checksum equal" \
    "($(tail -n 1 "$WORK/native/run.sha"))"
else
  echo "run mono-d10-a35-baffle (smoke, skin 0.4 d): differs (native < > portable):"
  cat "$WORK/run.diff"
  status=1
fi
[ "$status" = 0 ] && echo "portable_bits: PASS: the non-native build gives the native build's bits"
exit "$status"
