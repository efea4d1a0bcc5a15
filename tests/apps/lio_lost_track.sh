#!/usr/bin/env bash
# lio_lost_track.sh EAROL TOOL OUT: a recording whose LiDAR goes almost blank (3 points a scan
# from 5 s on, rewritten by the test-side tool TOOL) makes `earol lio` exit 1 with
# diverged: true, a stop_reason and every output written, its last line not "done"; the same
# recording untouched exits 0 with diverged: false.
set -u
earol=$1; tool=$2; out=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
"$earol" record --world maze --mount tilted --seed 3 --duration-s 12 --format mcap \
  --out "$out/rec.mcap" >/dev/null 2>&1 || fail "record"
/usr/bin/python3 "$tool" thin "$out/rec.mcap" "$out/blank.mcap" 5 3 >/dev/null || fail "thin"
field() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }

"$earol" lio --bag "$out/rec.mcap" --out "$out/ok" >/dev/null 2>"$out/ok.err"
rc=$?
[ "$rc" -eq 0 ] || fail "untouched recording: exit $rc: $(cat "$out/ok.err")"
[ "$(field "$out/ok/stats.json" diverged)" = False ] || fail "untouched recording diverged"
[ "$(field "$out/ok/stats.json" stop_reason)" = "end of recording" ] || fail "ok stop_reason"
[ "$(field "$out/ok/stats.json" scans_too_few_matches)" = 0 ] || fail "ok too few matches"
tail -n1 "$out/ok.err" | grep -q "^lio: done" || fail "ok run's last line: $(tail -n1 "$out/ok.err")"

"$earol" lio --bag "$out/blank.mcap" --out "$out/lost" >/dev/null 2>"$out/lost.err"
rc=$?
[ "$rc" -eq 1 ] || fail "lost run: exit $rc (expected 1): $(cat "$out/lost.err")"
for f in trajectory.tum map.pcd stats.json result.mcap; do
  [ -s "$out/lost/$f" ] || fail "lost run wrote no $f"
done
[ "$(field "$out/lost/stats.json" diverged)" = True ] || fail "lost run: diverged is not true"
reason=$(field "$out/lost/stats.json" stop_reason)
case "$reason" in *"lost track"*) ;; *) fail "stop_reason '$reason'" ;; esac
few=$(field "$out/lost/stats.json" scans_too_few_matches)
[ "$few" -ge 50 ] || fail "only $few scans with too few matches"
gap=$(field "$out/lost/stats.json" longest_time_without_update_s)
/usr/bin/python3 -c "import sys; sys.exit(0 if 5.0 < float(sys.argv[1]) < 8.0 else 1)" "$gap" ||
  fail "longest time without an update $gap s (the LiDAR went blank ~7 s before the end)"
last=$(tail -n1 "$out/lost.err")
case "$last" in *done*) fail "lost run's last line says done: $last" ;; esac
case "$last" in *"LOST TRACK"*) ;; *) fail "lost run's last line: $last" ;; esac
# The poses before the blank stretch are kept.
poses=$(grep -vc '^#' "$out/lost/trajectory.tum")
[ "$poses" -ge 30 ] || fail "only $poses poses kept from the lost run"
echo "ok: lost run exit 1, $few scans with too few matches, ${gap} s without an update, $poses poses kept"
