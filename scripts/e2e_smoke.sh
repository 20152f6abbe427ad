#!/usr/bin/env bash
# End-to-end smoke test (CTest `e2e_smoke`): the whole data path on the two-case smoke set at the
# `smoke` fidelity — sweep -> results/*.h5 -> fit -> report — and a sweep killed mid-way that,
# rerun, redoes only the unfinished case.
set -euo pipefail
BIN=$1
PY=${BB_PYTHON:-python3}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
R=$WORK/results
C=$WORK/cache
fail() { echo "e2e_smoke: FAIL: $*"; for f in "$WORK"/*.log "$R"/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -n 20 "$f"; }; done; exit 1; }

# 1. Start the sweep in its own process group; kill the group (as Ctrl-C would) once the first
#    case has finished and the second is running.
setsid "$BIN" sweep --set smoke --fidelity smoke --out "$R" --cache "$C" --threads-per-job 1 >"$WORK/sweep1.log" 2>&1 &
pid=$!
first=""
for _ in $(seq 1 900); do
  for c in mono-d10-a35-baffle mono-d10-a35-free; do [ -f "$R/$c.h5" ] && first=$c; done
  [ -n "$first" ] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.2
done
[ -n "$first" ] || fail "first case never finished"
other=mono-d10-a35-free
[ "$first" = mono-d10-a35-free ] && other=mono-d10-a35-baffle
sleep 1
kill -TERM -- "-$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
[ -f "$R/$other.h5" ] && fail "the killed case $other left a file under its final name"
echo "killed sweep after $first: $(ls "$R" | tr '\n' ' ')"

# 2. Rerun: only the unfinished case runs.
"$BIN" sweep --set smoke --fidelity smoke --out "$R" --cache "$C" --threads-per-job 1 >"$WORK/sweep2.log" 2>&1 || fail "resumed sweep failed"
grep -q "1 to run (1 current)" "$WORK/sweep2.log" || fail "resumed sweep did not skip the finished case"
grep -q "$first .*current (skipped)" "$WORK/sweep2.log" || fail "finished case not reported as skipped"
[ -f "$R/$other.h5" ] || fail "resumed sweep did not produce $other"
cat "$WORK/sweep2.log"

# 3. Fit and report from the files.
"$BIN" fit --source results --results "$R" --json "$R/fit.json" >"$WORK/fit.log" 2>&1 || fail "fit failed"
"$BIN" report --results "$R" --out "$WORK/report" --no-plots >"$WORK/report.log" 2>&1 || fail "report failed"
for f in index.html report.md diff.json; do [ -s "$WORK/report/$f" ] || fail "report did not write $f"; done
"$PY" - "$WORK/report/diff.json" <<'PYEOF' || fail "diff.json check"
import json, math, sys
from collections import Counter
d = json.load(open(sys.argv[1]))
rows, summary = d["rows"], d["summary"]
words = {"pass", "fail", "not run", "no data", "not judged", "holds", "does not hold"}
bad = [(r["key"], r["status"]) for r in rows if r["status"] not in words]
assert not bad, "unknown statuses: %s" % bad[:5]
key = {"pass": "pass", "fail": "fail", "not run": "not_run", "no data": "no_data",
       "not judged": "not_judged", "holds": "holds", "does not hold": "does_not_hold"}
# The summary is the rows counted: per group, and overall over the simulation groups only.
overall = Counter()
for g in {r["group"] for r in rows}:
    counted = Counter(key[r["status"]] for r in rows if r["group"] == g)
    for k in key.values():
        assert summary[g][k] == counted[k], (g, k, summary[g][k], counted[k])
    if g not in ("Model properties", "Run conditions"):
        overall.update(counted)
for k in key.values():
    assert summary["overall"][k] == overall[k], ("overall", k)
assert summary["overall"]["total"] == sum(
    1 for r in rows if r["group"] not in ("Model properties", "Run conditions"))
assert [r["key"] for r in rows if r["group"] == "Run conditions"] == ["setup_case_count case_count"]
# Every table cell of the two smoke cases is judged on a finite value of ours.
smoke = [r for r in rows if r["group"].startswith("Table") and r["case"].startswith("mono-d10-a35-")]
assert len(smoke) == 10, "Tables 3, 4, 6, 7 hold 10 cells of 10 mm at 35 deg, got %d" % len(smoke)
for r in smoke:
    assert r["status"] in ("pass", "fail") and isinstance(r["ours"], float) and math.isfinite(r["ours"]), r
# The claims on these two runs alone are judged (Fig. 2 energies, Fig. 9 peak time); the run-up
# start time reads not judged while the noise model has no scatter for it.
two = [r for r in rows if r["group"] == "Claims" and set(r["case"].split()) <= {"mono-d10-a35-free", "mono-d10-a35-baffle"}]
assert len(two) >= 10, "claims on the smoke cases: %d" % len(two)
for r in two:
    if r["key"] == "fig9_runup_start_time runup_start_time":
        assert r["status"] == "not judged" and "no noise model" in r["note"], r
        continue
    assert r["status"] in ("pass", "fail"), (r["key"], r["status"], r.get("note"))
# A case that was not run reads not run; claims needing the whole study, or a refit of it, too.
other = [r for r in rows if r["case"] == "mono-d16-a45-baffle"]
assert other and all(r["status"] == "not run" for r in other), "a case that was not run must read not run"
by_key = {r["key"]: r for r in rows}
for k in ("setup_case_count case_count", "fig5b_R2_over_R1 force_R2_over_R1_peak",
          "eq19_refit_intercept eq19_refit_a", "eq21_refit_exponent eq21_refit_q"):
    assert by_key[k]["status"] in ("not run", "no data"), (k, by_key[k]["status"])
# No pass without a value of ours; model properties apart.
assert all(r["ours"] is not None for r in rows if r["status"] == "pass")
model = [r for r in rows if r["group"] == "Model properties"]
assert len(model) == 2 and all(r["status"] == "holds" for r in model), model
assert all(r["tolerance_reason"] for r in rows if r["group"] == "Claims"), "a claim without its band's reason"
print("diff.json: %d rows; %d table cells and %d claims judged on the smoke cases; counts consistent"
      % (len(rows), len(smoke), len(two)))
PYEOF
echo "e2e_smoke: OK"
