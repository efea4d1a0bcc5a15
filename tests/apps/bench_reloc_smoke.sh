#!/usr/bin/env bash
# bench_reloc_smoke.sh EXE OUT: `earol bench reloc` on the maze with a few restarts writes the
# contract's fields with plausible values; an unknown world is refused.
set -u
exe=$1; out=$2
rm -rf "$out"; mkdir -p "$out"
"$exe" bench reloc --world maze --seed 1 --restarts 6 --json "$out/reloc.json"
code=$?
if [ "$code" != 0 ]; then echo "earol bench reloc exited with $code"; exit 1; fi
"$exe" bench reloc --world nowhere --json "$out/bad.json" 2> "$out/err.txt"
code=$?
[ "$code" = 2 ] || { echo "--world nowhere: exit $code, expected 2"; exit 1; }
grep -q -- "--world" "$out/err.txt" || { echo "no message naming --world:"; cat "$out/err.txt"; exit 1; }
/usr/bin/python3 - "$out/reloc.json" <<'PY'
import json, math, sys
j = json.load(open(sys.argv[1]))
for k in ["reloc_success_pct", "reloc_false_accept_pct", "reloc_error_m_median", "reloc_error_deg_median",
          "reloc_ms_median", "descriptor_recall_at1_pct_sh", "descriptor_recall_at1_pct_scancontext"]:
    assert k in j and math.isfinite(j[k]), k
for k in ["reloc_success_pct", "reloc_false_accept_pct", "reloc_refused_pct",
          "descriptor_recall_at1_pct_sh", "descriptor_recall_at1_pct_scancontext"]:
    assert 0.0 <= j[k] <= 100.0, (k, j[k])
assert abs(j["reloc_success_pct"] + j["reloc_false_accept_pct"] + j["reloc_refused_pct"] - 100.0) < 1e-6, j
assert j["restarts"] == 6 and len(j["per_restart"]) == 6, j["restarts"]
assert j["keyframes"] >= 10 and j["map_points"] > 1000, (j["keyframes"], j["map_points"])
# A working relocalizer finds some restarts to centimetres, in well under a second each.
found = [r for r in j["per_restart"] if r["accepted"] and r["error_m"] < 0.05 and r["error_deg"] < 0.5]
assert len(found) >= 1, j["per_restart"]
assert j["reloc_success_pct"] > 0.0 and j["reloc_error_m_median"] < 5.0, j
assert 0.0 < j["reloc_ms_median"] < 5000.0, j["reloc_ms_median"]
assert all(("reason" in r) != r["accepted"] for r in j["per_restart"]), j["per_restart"]
print("ok:", {k: j[k] for k in ["reloc_success_pct", "reloc_error_m_median", "reloc_ms_median",
      "descriptor_recall_at1_pct_sh", "descriptor_recall_at1_pct_scancontext"]})
PY
