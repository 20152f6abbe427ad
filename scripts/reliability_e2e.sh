#!/usr/bin/env bash
# Reliability end-to-end (CTest `reliability_e2e`, issues 15 and 28): the real program under a
# full disk (a file-size limit, and a real small tmpfs where this machine allows a mount), SIGTERM
# and SIGKILL to a sweep, and a second sweep on a folder a first one is running in.
# Smoke fidelity, one thread, runs cut short: about a minute.
set -euo pipefail
BIN=$1
WORK=$(mktemp -d)
started=()
mounted=""
cleanup() {
  for p in "${started[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  [ -z "$mounted" ] || umount "$mounted" 2>/dev/null || true
  rm -rf "$WORK"
}
trap cleanup EXIT
R=$WORK/results
C=$WORK/cache
CASE=mono-d10-a35-free
LOG=$R/$CASE.log
fail() {
  echo "reliability_e2e: FAIL: $*"
  for f in "$WORK"/*.out "$LOG"; do [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }; done
  exit 1
}
# Polls a condition for up to $1 seconds.
wait_for() { local t=$1; shift; for _ in $(seq 1 $((t * 10))); do "$@" && return 0; sleep 0.1; done; return 1; }
alive() { kill -0 "$1" 2>/dev/null && ! grep -q '^State:.*Z' "/proc/$1/status" 2>/dev/null; }
stepping() { grep -q "dt/T_R" "$LOG" 2>/dev/null; }
# The sweep starts its runs from any of its threads, so look for the parent in every process.
child_of() {
  local f
  for f in /proc/[0-9]*/status; do
    grep -qs "^PPid:[[:space:]]*$1\$" "$f" && { f=${f#/proc/}; echo "${f%/status}"; return 0; }
  done
  return 0
}
# A sweep of the one case in the background; a run long enough to be killed mid-way.
start_sweep() {
  rm -f "$LOG"
  "$BIN" sweep --set "$CASE" --fidelity smoke --out "$R" --cache "$C" --threads-per-job 1 \
    --max-time 2.0 >"$WORK/$1.out" 2>&1 &
  sweep_pid=$!
  started+=("$sweep_pid")
  wait_for 60 stepping || fail "$1: the run never started stepping"
  run_pid=$(child_of "$sweep_pid")
  [ -n "$run_pid" ] || fail "$1: no child run found"
  started+=("$run_pid")
}

"$BIN" packing "$CASE" --fidelity smoke --cache "$C" --csv "$WORK/packing.csv" --threads 1 \
  >"$WORK/packing.out" 2>&1 || fail "packing"

# 1. Disk full (a file-size limit; SIGXFSZ ignored, so writes fail as on a full disk): the write
#    is refused with rc 2 and a reason, the previous file stays byte for byte, no .part is left,
#    and the process does not crash in HDF5's exit clean-up (it did: rc 139).
cat >"$WORK/scene.json" <<'EOF'
{"dt": 1e-7, "duration": 2e-3, "gravity": [0, 0, 0], "skin": 0.0005,
 "materials": [{"name": "p", "density": 2650, "young": 5e10, "poisson": 0.12}],
 "pairs": [{"a": "p", "b": "p", "restitution": 0.5, "friction": 0.7}],
 "particles": [{"pos": [-0.006, 0, 0], "radius": 0.005, "material": "p", "vel": [1, 0, 0]},
               {"pos": [0.006, 0, 0], "radius": 0.005, "material": "p", "vel": [-1, 0, 0]}],
 "record": {"interval": 1e-6, "particles": true, "walls": false}}
EOF
"$BIN" scene "$WORK/scene.json" --out "$WORK/scene.h5" >"$WORK/scene1.out" 2>&1 || fail "scene"
size=$(stat -c %s "$WORK/scene.h5")
[ "$size" -gt 131072 ] || fail "the scene output ($size bytes) is too small for the 64 kB limit"
before=$(md5sum <"$WORK/scene.h5")
set +e
(trap '' XFSZ; ulimit -f 64; exec "$BIN" scene "$WORK/scene.json" --out "$WORK/scene.h5") >"$WORK/scene2.out" 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "full disk: rc $rc, expected 2"
grep -q "cannot write.*File too large.*previous file is kept" "$WORK/scene2.out" || fail "full disk: no reason given"
[ "$(md5sum <"$WORK/scene.h5")" = "$before" ] || fail "full disk: the previous output was replaced"
[ ! -e "$WORK/scene.h5.part" ] || fail "full disk: a .part was left"
echo "1. full disk: rc 2, previous file kept: $(tail -n 1 "$WORK/scene2.out")"

# 2. SIGTERM to the sweep (kill PID, timeout, a Slurm time limit): the child run stops too, the
#    sweep says so and exits 143; no result, no partial file.
start_sweep term
kill -TERM "$sweep_pid"
set +e; wait "$sweep_pid"; rc=$?; set -e
[ "$rc" -eq 143 ] || fail "SIGTERM: sweep rc $rc, expected 143"
wait_for 5 bash -c "! kill -0 $run_pid 2>/dev/null" || fail "SIGTERM: the child run $run_pid outlived the sweep"
grep -q "stopped by SIGTERM; stopped 1 child run(s) ($CASE)" "$WORK/term.out" || fail "SIGTERM: no stop message"
grep -q "stopped by SIGTERM" "$LOG" || fail "SIGTERM: the run did not say it was stopped"
[ ! -e "$R/$CASE.h5" ] && [ ! -e "$R/$CASE.h5.part" ] || fail "SIGTERM: a result or part file was left"
echo "2. SIGTERM: sweep 143, child gone"

# 3. SIGKILL to the sweep (cannot be caught): the child dies with it (PR_SET_PDEATHSIG), so a
#    resumed sweep is not refused by the run lock.
start_sweep kill
kill -KILL "$sweep_pid"
wait "$sweep_pid" 2>/dev/null || true
wait_for 10 bash -c "! kill -0 $run_pid 2>/dev/null || grep -q '^State:.*Z' /proc/$run_pid/status" ||
  fail "SIGKILL: the orphan run $run_pid is still running"
"$BIN" sweep --set "$CASE" --fidelity smoke --out "$R" --cache "$C" --threads-per-job 1 \
  --max-time 0.1 >"$WORK/resume.out" 2>&1 || fail "SIGKILL: the resumed sweep failed"
[ -f "$R/$CASE.h5" ] || fail "SIGKILL: the resumed sweep wrote no result"
grep -q "est. (s) *wall (s)" "$WORK/resume.out" || fail "the sweep's table has no estimated against actual time"
echo "3. SIGKILL: orphan gone, resumed sweep ran"

# 4. A second sweep on the folder while the first runs the case: it refuses (rc 2, running
#    elsewhere) and leaves the live run's log alone.
rm -f "$R/$CASE.h5"
start_sweep first
head_before=$(head -n 2 "$LOG")
set +e
"$BIN" sweep --set "$CASE" --fidelity smoke --out "$R" --cache "$C" --threads-per-job 1 \
  --max-time 2.0 >"$WORK/second.out" 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "second sweep: rc $rc, expected 2"
grep -q "running elsewhere" "$WORK/second.out" || fail "second sweep: did not say running elsewhere"
[ "$(head -n 2 "$LOG")" = "$head_before" ] || fail "second sweep: the live log was rewritten"
kill -TERM "$sweep_pid"
wait "$sweep_pid" 2>/dev/null || true
echo "4. second sweep: refused, live log intact"

# 5. Issue 28, items 1-3: the outputs that are not HDF5 (packing --csv, report --out) and a run's
#    checkpoint on a full disk. A write is refused with rc 2 and the system's reason, the previous
#    files stay byte for byte and no temporary file is left; a checkpoint that cannot be written is
#    warned about once and the run goes on to its result. First under a file-size limit, then on a
#    real small tmpfs where this machine allows a mount.
# The md5 of every file in folder $1.
sums_of() { (cd "$1" && md5sum -- * 2>/dev/null) || true; }
# `$@` under a file-size limit of $LIMIT_KB kB, output to $WORK/$OUT; sets rc.
limited() {
  set +e
  (trap '' XFSZ; ulimit -f "$LIMIT_KB"; exec "$@") >"$WORK/$OUT" 2>&1
  rc=$?
  set -e
}
# Output $WORK/$1 and folder $2 after a refused write: rc 2, reason $3, files as $4, no temporary.
expect_refused() {
  [ "$rc" -eq 2 ] || fail "$1: rc $rc, expected 2"
  grep -q "cannot write.*($3).*$5" "$WORK/$1" || fail "$1: no reason given"
  [ "$(sums_of "$2")" = "$4" ] || fail "$1: a previous file was replaced or a partial one left"
  ! ls -a "$2" | grep -q '\.part\|\.tmp' || fail "$1: a temporary file was left: $(ls "$2")"
}
# A run that checkpoints at every sample, started by `$@`; rc 0, warned once, its result written,
# nothing left.
checkpoint_run() {
  "$@" "$BIN" run "$CASE" --fidelity smoke --out "$CK" --cache "$C" --threads 1 --max-time 0.3 \
    --checkpoint-every 0.00001 --no-shared-approach >"$WORK/$OUT" 2>&1 || rc=$?
}
expect_run_on() {
  [ "$rc" -eq 0 ] || fail "$1: rc $rc, expected 0 (a checkpoint is an optimisation)"
  [ "$(grep -c "warning: cannot write the run checkpoint.*($2)" "$WORK/$1")" -eq 1 ] ||
    fail "$1: the failed checkpoint was not warned about exactly once"
  [ -f "$CK/$CASE.h5" ] || fail "$1: no result"
  ! ls -a "$CK" | grep -q '\.part\|\.tmp\|\.resume' || fail "$1: left $(ls "$CK")"
}
mkdir -p "$WORK/empty" "$WORK/csv" "$WORK/rep"
cp "$WORK/packing.csv" "$WORK/csv/packing.csv"
"$BIN" report --no-plots --results "$WORK/empty" --out "$WORK/rep" >"$WORK/rep1.out" 2>&1 || fail "report"
csv_sums=$(sums_of "$WORK/csv")
rep_sums=$(sums_of "$WORK/rep")
LIMIT_KB=8 OUT=csv2.out limited "$BIN" packing "$CASE" --fidelity smoke --cache "$C" \
  --csv "$WORK/csv/packing.csv" --threads 1
expect_refused csv2.out "$WORK/csv" "File too large" "$csv_sums" "previous file is kept"
LIMIT_KB=8 OUT=rep2.out limited "$BIN" report --no-plots --results "$WORK/empty" --out "$WORK/rep"
expect_refused rep2.out "$WORK/rep" "File too large" "$rep_sums" "previous file is kept"
# Room for the result (45 kB) but not for a checkpoint (its 2,402 spheres' state, > 200 kB).
rc=0
CK=$WORK/ck OUT=ck1.out checkpoint_run bash -c 'trap "" XFSZ; ulimit -f 120; exec "$@"' limit
CK=$WORK/ck expect_run_on ck1.out "File too large"
echo "5. file-size limit: packing --csv and report refused, previous files kept; checkpoint warned once, the run finished"

# 6. The same on a real tmpfs, which fills across files (ENOSPC): where mounting is not allowed
#    (not root, a container without CAP_SYS_ADMIN) this part says so and is skipped.
TM=$WORK/tmpfs
mkdir -p "$TM"
if ! mount -t tmpfs -o size=1600k tmpfs "$TM" 2>"$WORK/mount.err"; then
  echo "6. SKIP: cannot mount a small tmpfs here ($(head -n 1 "$WORK/mount.err")): the full-disk checks above used a file-size limit only"
else
  mounted=$TM
  # Leaves $1 kB free on the tmpfs (a filler file, removed by unfill).
  fill_to() {
    local avail
    avail=$(df --output=avail -k "$TM" | tail -n 1)
    [ "$avail" -gt "$1" ] || return 0
    dd if=/dev/zero of="$TM/fill.$RANDOM" bs=1k count=$((avail - $1)) 2>/dev/null || true
  }
  unfill() { rm -f "$TM"/fill.*; }
  # A fresh report on a disk with 600 kB free (the issue's case: diff.json fits, report.md does
  # not): refused, and no report.md or index.html, whole or partial, is left.
  mkdir -p "$TM/rep" && fill_to 600
  set +e; "$BIN" report --no-plots --results "$WORK/empty" --out "$TM/rep" >"$WORK/rep3.out" 2>&1; rc=$?; set -e
  [ "$rc" -eq 2 ] || fail "tmpfs report: rc $rc, expected 2"
  grep -q "cannot write the report.*(No space left on device).*no file was written" "$WORK/rep3.out" ||
    fail "tmpfs report: no reason given"
  [ ! -e "$TM/rep/report.md" ] && [ ! -e "$TM/rep/index.html" ] || fail "tmpfs report: a partial report was left"
  ! ls -a "$TM/rep" | grep -q '\.part\|\.tmp' || fail "tmpfs report: a temporary file was left"
  # A disk holding an older report and an older packing, then filled: both kept byte for byte.
  unfill
  "$BIN" report --no-plots --results "$WORK/empty" --out "$TM/rep" >"$WORK/rep4.out" 2>&1 || fail "tmpfs report with room"
  mkdir -p "$TM/csv" && cp "$WORK/packing.csv" "$TM/csv/packing.csv"
  rep_sums=$(sums_of "$TM/rep")
  csv_sums=$(sums_of "$TM/csv")
  fill_to 0
  set +e; "$BIN" report --no-plots --results "$WORK/empty" --out "$TM/rep" >"$WORK/rep5.out" 2>&1; rc=$?; set -e
  expect_refused rep5.out "$TM/rep" "No space left on device" "$rep_sums" "previous file is kept"
  set +e
  "$BIN" packing "$CASE" --fidelity smoke --cache "$C" --csv "$TM/csv/packing.csv" --threads 1 >"$WORK/csv3.out" 2>&1
  rc=$?
  set -e
  expect_refused csv3.out "$TM/csv" "No space left on device" "$csv_sums" "previous file is kept"
  # An HDF5 output on the full disk: the library creates its part file, then fails; none is left.
  set +e; "$BIN" scene "$WORK/scene.json" --out "$TM/scene.h5" >"$WORK/scene3.out" 2>&1; rc=$?; set -e
  [ "$rc" -eq 2 ] || fail "tmpfs scene: rc $rc, expected 2"
  [ ! -e "$TM/scene.h5.part" ] && [ ! -e "$TM/scene.h5" ] || fail "tmpfs scene: a part file was left"
  # Results on the tmpfs with 120 kB free: the result fits, a checkpoint does not.
  unfill
  rm -rf "$TM/rep" "$TM/csv"
  fill_to 120
  rc=0
  CK=$TM/ck OUT=ck2.out checkpoint_run env
  CK=$TM/ck expect_run_on ck2.out "No space left on device"
  unfill
  umount "$TM" && mounted=""
  echo "6. tmpfs: report refused with nothing partial left, the older report and packing kept, no HDF5 part left; checkpoint warned once, the run finished"
fi
echo "reliability_e2e: OK"
