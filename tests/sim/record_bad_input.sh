#!/usr/bin/env bash
# record_bad_input.sh EAROL DIR: each bad input to `earol record` exits 2 with a one-line
# message naming the problem.
set -u
earol=$1; dir=$2
rm -rf "$dir"; mkdir -p "$dir"
fail=0
check() {  # check TEXT ARGS...
  local text=$1; shift
  local err code
  err=$("$earol" record "$@" 2>&1 >/dev/null); code=$?
  if [ "$code" != 2 ]; then echo "FAIL ($*): exit $code, expected 2: $err"; fail=1; return; fi
  if ! printf '%s' "$err" | grep -qF -- "$text"; then echo "FAIL ($*): '$err' lacks '$text'"; fail=1; return; fi
  if [ "$(printf '%s' "$err" | grep -c '')" != 1 ]; then echo "FAIL ($*): not one line: $err"; fail=1; return; fi
  echo "ok: $err"
}
check "known: maze, outdoor, open_field" --world moon --out "$dir/x.bag"
printf 'objects:\n  - {type: box, center: [0, 0, 1], size: [1, 1]}\n' > "$dir/bad.yaml"
check "bad.yaml" --world "$dir/bad.yaml" --out "$dir/x.bag"
check "size" --world "$dir/bad.yaml" --out "$dir/x.bag"
printf '0.0 0 0 1 0 0 0 1\n0.1 0.1 0 1 0 0 0 1\n0.05 0.2 0 1 0 0 0 1\n' > "$dir/back.tum"
check "back.tum" --world maze --path "$dir/back.tum" --out "$dir/x.bag"
printf '# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n' > "$dir/empty.pcd"
check "empty.pcd" --world "$dir/empty.pcd" --out "$dir/x.bag"
printf "ground: {height_m: 0}\n" > "$dir/nopath.yaml"
check "has no built-in flight path" --world "$dir/nopath.yaml" --out "$dir/x.bag"
check "--mount-error-deg must be finite and within [-10, 10] deg, got 12" --mount-error-deg 12 --out "$dir/x.bag"
check "--mount-error-deg must be finite and within [-10, 10] deg, got nan" --mount-error-deg nan --out "$dir/x.bag"
exit $fail
