#!/usr/bin/env bash
# cli_check.sh CODE TEXT EXE ARGS...: run EXE ARGS, require exit code CODE and TEXT in the
# output; a failing command (CODE != 0) must print exactly one line on stderr.
set -u
expected_code=$1; expected_text=$2; shift 2
out=$("$@" 2>/tmp/earol_cli_err.$$); code=$?
err=$(cat /tmp/earol_cli_err.$$); rm -f /tmp/earol_cli_err.$$
if [ "$code" != "$expected_code" ]; then
  echo "exit code $code, expected $expected_code"; echo "stdout: $out"; echo "stderr: $err"; exit 1
fi
if [ -n "$expected_text" ] && ! printf '%s\n%s\n' "$out" "$err" | grep -qF -- "$expected_text"; then
  echo "output lacks '$expected_text'"; echo "stdout: $out"; echo "stderr: $err"; exit 1
fi
if [ "$expected_code" != 0 ] && [ "$(printf '%s' "$err" | grep -c '')" != 1 ]; then
  echo "expected a one-line error, got:"; echo "$err"; exit 1
fi
echo "ok: exit $code"
