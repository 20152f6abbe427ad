#!/usr/bin/env bash
# Real single-node Slurm integration test for the job-array scale-out (experiments/src/slurm.*).
#
#   scripts/slurm_integration_test.sh [TEST_EXPERIMENTS_BINARY]
#
# Starts its own munged, slurmctld and slurmd (one node: this machine, all its CPUs; state, spool,
# sockets and logs under a temp dir; non-default ports), has the test program write the job-array
# and finish scripts and submit them through the real sbatch (test SlurmIntegration.
# DISABLED_WriteAndSubmit), waits for the array and its afterany-dependent finish job, checks
# every task's output, log and final state, then stops the daemons it started.
# The jobs run a stand-in for bafflebench (records its arguments, OMP_NUM_THREADS and the array
# task id), so the test takes seconds. Set BB_SLURM_IT_REAL=/path/to/bafflebench to run the two
# smoke cases at the smoke fidelity with the real program instead (minutes).
# Prints SKIP and exits 77 (CTest's SKIP_RETURN_CODE for this test, so a skip reads "Skipped",
# never "Passed") when slurm-wlm or munge is not installed or when not run as root.
# BB_SLURM_IT_KEEP=1 keeps the temp dir.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(dirname "$HERE")
TEST_BIN=${1:-$ROOT/build-slurm/tests/test_experiments}

SKIP_CODE=77
skip() {
    echo "SKIP: $*"
    exit "$SKIP_CODE"
}
for p in slurmctld slurmd sbatch squeue scontrol sinfo; do
    command -v "$p" >/dev/null 2>&1 || skip "slurm-wlm is not installed ($p not on PATH; apt-get install -y slurm-wlm munge)"
done
for p in munged munge unmunge; do
    command -v "$p" >/dev/null 2>&1 || skip "munge is not installed ($p not on PATH; apt-get install -y slurm-wlm munge)"
done
[ "$(id -u)" -eq 0 ] || skip "slurmd must run as root to start jobs (running as uid $(id -u))"
[ -x "$TEST_BIN" ] || {
    echo "FAIL: test program $TEST_BIN not found (build the test_experiments target)"
    exit 1
}

T0=$(date +%s)
WORK=$(mktemp -d /tmp/bb-slurm-it.XXXXXX)
chmod 755 "$WORK"
PIDS=()
cleanup() {
    local rc=$?
    # Stop only the daemons this script started, newest first, by their process ids.
    for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do
        kill -TERM "${PIDS[i]}" 2>/dev/null || true
    done
    for pid in "${PIDS[@]}"; do
        for _ in $(seq 1 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -KILL "$pid" 2>/dev/null || true
        wait "$pid" 2>/dev/null || true
    done
    if [ "${BB_SLURM_IT_KEEP:-0}" = 1 ] || [ "$rc" -ne 0 ]; then
        echo "slurm_integration_test: files kept in $WORK"
    else
        rm -rf "$WORK"
    fi
    exit "$rc"
}
trap cleanup EXIT

dump_logs() {
    for f in "$WORK"/log/*.log "$WORK"/job/results/slurm/*.log; do
        [ -f "$f" ] || continue
        echo "--- $f"
        tail -n 30 "$f"
    done
}
fail() {
    echo "slurm_integration_test: FAIL: $*"
    dump_logs
    exit 1
}

mkdir -p "$WORK"/{etc,log,run,state,spool,munge,job}
chmod 700 "$WORK/munge"

# 1. munge: own key, socket, pid, log and seed files.
dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$WORK/munge/munge.key"
SOCK=$WORK/munge/munge.socket
munged -F --force --key-file="$WORK/munge/munge.key" --socket="$SOCK" \
    --pid-file="$WORK/munge/munged.pid" --log-file="$WORK/log/munged.log" \
    --seed-file="$WORK/munge/munged.seed" >"$WORK/log/munged.out.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 1 50); do
    [ -S "$SOCK" ] && break
    sleep 0.1
done
munge -n -S "$SOCK" | unmunge -S "$SOCK" >/dev/null || fail "munge credential round trip failed"

# 2. slurm.conf: this host, all its CPUs, no cgroups, no accounting.
NODE=$(hostname -s)
CPUS=$(nproc)
PORT=$((20000 + RANDOM % 20000))
export SLURM_CONF=$WORK/etc/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=bbtest
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/run/slurmctld.pid
SlurmdPidFile=$WORK/run/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
MailProg=/bin/true
MinJobAge=600
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS State=UNKNOWN
PartitionName=bbtest Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF

# 3. The daemons, in the foreground (-D) as background jobs of this script.
slurmctld -D -i -f "$SLURM_CONF" >"$WORK/log/slurmctld.out.log" 2>&1 &
PIDS+=($!)
slurmd -D -N "$NODE" -f "$SLURM_CONF" >"$WORK/log/slurmd.out.log" 2>&1 &
PIDS+=($!)
state=""
for _ in $(seq 1 120); do
    state=$(sinfo -h -n "$NODE" -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    for pid in "${PIDS[@]}"; do kill -0 "$pid" 2>/dev/null || fail "a daemon exited during start-up"; done
    sleep 0.5
done
[ "$state" = idle ] || fail "node $NODE never became idle (state '$state')"
echo "slurm up: node $NODE, $CPUS CPUs, port $PORT, $(sinfo -V)"

# 4. Write and submit through the generated scripts.
if [ -n "${BB_SLURM_IT_REAL:-}" ]; then
    EXE=$BB_SLURM_IT_REAL
    CASES=(mono-d10-a35-free mono-d10-a35-baffle)
    FID=smoke
else
    EXE=$WORK/fake_bafflebench
    CASES=(mono-d10-a35-free mono-d10-a35-baffle bi-psd2-a25-free bi-psd2-a25-baffle)
    FID=quick
    cat >"$EXE" <<'EOF'
#!/bin/bash
# Stand-in for bafflebench: writes what a real run would, with the context it ran in.
set -eu
cmd=$1
shift
out="" json=""
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
    case ${args[i]} in
    --out) out=${args[i + 1]} ;;
    --json) json=${args[i + 1]} ;;
    esac
done
ctx="task=${SLURM_ARRAY_TASK_ID:-none} job=${SLURM_JOB_ID:-none} omp=${OMP_NUM_THREADS:-unset} args=$*"
case $cmd in
run)
    mkdir -p "$out"
    sleep 1
    echo "$ctx" >"$out/$1.h5.part"
    mv "$out/$1.h5.part" "$out/$1.h5"
    ;;
fit) echo "$ctx results=$(ls "$(dirname "$json")"/*.h5 | wc -l)" >"$json" ;;
report)
    mkdir -p "$out"
    echo "$ctx" >"$out/index.html"
    ;;
esac
echo "fake bafflebench $cmd done"
EOF
    chmod 755 "$EXE"
fi
joined=$(
    IFS=,
    echo "${CASES[*]}"
)
BB_SLURM_IT_OUT=$WORK/job BB_SLURM_IT_EXE=$EXE BB_SLURM_IT_CASES=$joined BB_SLURM_IT_FIDELITY=$FID \
    BB_SLURM_IT_THREADS=1 "$TEST_BIN" --gtest_also_run_disabled_tests \
    --gtest_filter=SlurmIntegration.DISABLED_WriteAndSubmit >"$WORK/log/submit.log" 2>&1 ||
    {
        cat "$WORK/log/submit.log"
        fail "writing or submitting the scripts failed"
    }
R=$WORK/job/results
read -r AID FID_JOB <"$R/slurm/jobids.txt" || fail "no job ids"
echo "submitted array job $AID (${#CASES[@]} tasks) and finish job $FID_JOB"
scontrol show job "$FID_JOB" | grep -q "Dependency=afterany:${AID}" ||
    fail "finish job $FID_JOB does not depend on afterany:$AID"

# 5. Wait for both jobs to leave the queue.
LIMIT=${BB_SLURM_IT_TIMEOUT:-$([ -n "${BB_SLURM_IT_REAL:-}" ] && echo 1800 || echo 120)}
start=$(date +%s)
while [ -n "$(squeue -h -j "$AID,$FID_JOB" -o %i 2>/dev/null)" ]; do
    [ $(($(date +%s) - start)) -lt "$LIMIT" ] || {
        squeue
        fail "jobs still queued after $LIMIT s"
    }
    sleep 1
done

# 6. Every task ran its own case and logged where the script said; the finish job came last.
for ((i = 0; i < ${#CASES[@]}; i++)); do
    c=${CASES[i]}
    [ -s "$R/$c.h5" ] || fail "no result for $c"
    [ -s "$R/slurm/${AID}_$i.log" ] || fail "no log $R/slurm/${AID}_$i.log"
    grep -q "task $i runs $c on .* with 1 threads" "$R/slurm/${AID}_$i.log" || fail "task $i log does not name $c"
    if [ -z "${BB_SLURM_IT_REAL:-}" ]; then
        grep -q "^task=$i job=[0-9]* omp=1 args=$c --fidelity $FID --threads 1 --out $R --cache $WORK/job/cache$" "$R/$c.h5" ||
            fail "task $i ran with the wrong context: $(cat "$R/$c.h5")"
    fi
    scontrol show job "${AID}_$i" | grep -q "JobState=COMPLETED" || fail "task $i did not complete"
done
scontrol show job "$FID_JOB" | grep -q "JobState=COMPLETED" || fail "finish job did not complete"
[ -s "$R/slurm/finish_$FID_JOB.log" ] || fail "no finish log"
grep -q "no result for" "$R/slurm/finish_$FID_JOB.log" && fail "finish job ran before every result arrived"
[ -s "$R/fit.json" ] || fail "fit did not write fit.json"
[ -s "$R/report/index.html" ] || fail "report did not write index.html"
if [ -z "${BB_SLURM_IT_REAL:-}" ]; then
    grep -q "results=${#CASES[@]}$" "$R/fit.json" || fail "fit saw $(cat "$R/fit.json")"
fi
echo "slurm_integration_test: OK (${#CASES[@]} array tasks + finish job on a real slurmctld/slurmd, $(($(date +%s) - T0)) s)"
