#!/usr/bin/env bash
# lio_mount_check.sh EAROL OUT: the mount told by gravity at rest. A recording made with the
# LiDAR upright is refused under --mount tilted (exit 2, one line naming --mount upright) and
# read under --mount upright, whose stats.json says the mount was detected as upright; the same
# for a tilted recording the other way round.
set -u
earol=$1; out=$2
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
for mount in upright tilted; do
  other=tilted; [ "$mount" = tilted ] && other=upright
  "$earol" record --world maze --mount "$mount" --seed 4 --duration-s 4 --out "$out/$mount.bag" \
    >/dev/null 2>&1 || fail "record $mount"
  msg=$("$earol" lio --bag "$out/$mount.bag" --mount "$other" --out "$out/wrong_$mount" 2>&1 >/dev/null)
  rc=$?
  [ "$rc" -eq 2 ] || fail "$mount recording under --mount $other: exit $rc: $msg"
  [ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "not one line: $msg"
  case "$msg" in *"pass --mount $mount"*) ;; *) fail "message does not name --mount $mount: $msg" ;; esac
  "$earol" lio --bag "$out/$mount.bag" --mount "$mount" --out "$out/right_$mount" >/dev/null \
    2>"$out/right_$mount.err" || fail "$mount recording under --mount $mount: $(cat "$out/right_$mount.err")"
  grep -q "\"mount_detected\": *\"$mount\"" "$out/right_$mount/stats.json" ||
    fail "mount_detected is not $mount"
done
echo "ok: contradicting mounts refused, matching ones detected"
