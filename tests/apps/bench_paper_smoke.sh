#!/usr/bin/env bash
# bench_paper_smoke.sh EXE OUT: `earol bench paper --quick` on one seed writes results.json with
# the issue's headline fields, all finite, and nothing machine-dependent (times go to
# timing.json: 5 runs, the 4 localization cells as 2 runs), and a report labelled as quick mode.
set -u
exe=$1; out=$2
rm -rf "$out"
"$exe" bench paper --out "$out" --seeds 1 --quick --jobs 2 --no-plots
code=$?
if [ "$code" != 0 ]; then echo "earol bench paper exited with $code"; cat "$out"/runs/*/log.txt | tail -20; exit 1; fi
grep -q "QUICK MODE" "$out/report.md" || { echo "report.md is not labelled as quick mode"; exit 1; }
/usr/bin/python3 - "$out/results.json" "$out/timing.json" <<'PY'
import json, math, sys
r = json.load(open(sys.argv[1]))
t = json.load(open(sys.argv[2]))
need = ["tracking_cumulative_reduction_pct", "tracking_max_reduction_pct", "entropy_improvement_pct",
        "max_angle_off_center_deg_perception", "max_angle_off_center_deg_differential",
        "z_drift_max_m_tilted_earol", "z_drift_max_m_upright_baseline", "outdoor_map_error_median_m"]
bad = [k for k in need if not isinstance(r.get(k), (int, float)) or not math.isfinite(r[k])]
assert not bad, f"missing or not finite: {bad}"
assert r["quick"] is True and r["seeds"] == [1], r["seeds"]
assert 0.0 <= r["max_angle_off_center_deg_perception"] <= 180.0
assert 0.0 <= r["outdoor_map_error_median_m"] < 1.0
loc = r["items"]["localization"]
assert set(loc) == {"tilted_earol", "tilted_baseline", "upright_earol", "upright_baseline"}, loc.keys()
assert not r["failed_runs"], r["failed_runs"]
assert len(r["runs"]) == 5 and all(set(run) == {"name", "exit_code"} for run in r["runs"]), r["runs"]
timed = [k for k in r if "time" in k or "wall" in k or k == "jobs"]
assert not timed, f"machine-dependent fields in results.json: {timed}"
assert {k: v["runs"] for k, v in t["by_kind"].items()} == {"outdoor": 1, "track": 2, "localization": 2}, t["by_kind"]
assert all(run["cpu_s"] > 0.0 and run["wall_s"] > 0.0 for run in t["runs"]), t["runs"]
assert t["by_kind"]["localization"]["record_cpu_s_sum"] > 0.0 and t["by_kind"]["localization"]["lio_cpu_s_sum"] > 0.0
for m in ("tilted", "upright"):
    for mode in ("earol", "baseline"):
        assert loc[f"{m}_{mode}"]["z_drift_max_m"]["n"] == 1, (m, mode)
print("ok:", {k: round(r[k], 4) for k in need})
PY
