#!/usr/bin/env bash
# End-to-end check of the dashboard (web/) in Debian's Chromium, driven by playwright-core
# (tests/e2e/dashboard.mjs): live telemetry, a trial, the E-STOP confirmed through the protocol,
# the refusal without the token, and a 1366x768 screenshot in the output folder.
# Skips (exit 0) without /usr/bin/chromium or web/node_modules, unless ARMREHAB_REQUIRE_BROWSER
# is set; scripts/install-deps.sh installs both.
# Usage: ARMREHAB=path/to/armrehab [ARMREHAB_E2E_OUT=DIR] bash dashboard_test.sh
SUITE=dashboard
source "$(dirname "$0")/lib.sh"

here=$(cd "$(dirname "$0")" && pwd)
source_dir=${ARMREHAB_SOURCE_DIR:-$(cd "$here/../.." && pwd)}
out=${ARMREHAB_E2E_OUT:-$tmp}

missing=()
[[ -x /usr/bin/chromium ]] || missing+=("/usr/bin/chromium")
[[ -f "$source_dir/web/node_modules/playwright-core/index.mjs" ]] || missing+=("web/node_modules")
if [[ ${#missing[@]} -gt 0 ]]; then
  if [[ -n "${ARMREHAB_REQUIRE_BROWSER:-}" ]]; then
    fail "browser test prerequisites" "missing ${missing[*]} (run scripts/install-deps.sh)"
    finish
    exit
  fi
  echo "$SUITE: skipped: missing ${missing[*]} (run scripts/install-deps.sh; set ARMREHAB_REQUIRE_BROWSER=1 to fail instead)"
  exit 0
fi

# The EMU, with SCHED_FIFO where allowed (a loaded machine without it may overrun the loop often
# enough that the supervisor refuses to enable: overrun_budget, docs/safety.md).
"$ARMREHAB" serve --robot emu --fifo --port 0 --web "$source_dir/web" >"$tmp/serve.out" 2>"$tmp/serve.err" &
pid=$!
url=""
for _ in $(seq 1 100); do
  url=$(grep -o 'http://127\.0\.0\.1:[0-9]*/?token=[^ ]*' "$tmp/serve.out" 2>/dev/null | head -n 1)
  [[ -n $url ]] && break
  sleep 0.1
done
if [[ -z $url ]]; then
  fail "serve prints the URL to open" "$(head -c 300 "$tmp/serve.err")"
  kill -9 $pid 2>/dev/null
  finish
  exit
fi
pass "serve prints the URL to open"

# The browser checks print "ok   NAME" / "FAIL NAME: DETAIL" lines; count them here.
node "$here/dashboard.mjs" "$url" "$out" >"$tmp/node.out" 2>"$tmp/node.err"
node_rc=$?
while IFS= read -r line; do
  case $line in
    "ok   "*) pass "${line#ok   }" ;;
    "FAIL "*) name=${line#FAIL }; fail "${name%%: *}" "${name#*: }" ;;
    *) echo "$line" ;;
  esac
done <"$tmp/node.out"
if [[ $node_rc -ne 0 ]] && ! grep -q '^FAIL ' "$tmp/node.out"; then
  fail "dashboard.mjs runs" "exit $node_rc, $(tail -c 400 "$tmp/node.err")"
fi
[[ -s "$out/dashboard.png" ]] && pass "the screenshot is in $out/dashboard.png" || fail "the screenshot is saved"

# SIGTERM: the e-stop of the stop, then exit 0.
kill -TERM $pid
wait $pid
status=$?
[[ $status -eq 0 ]] && pass "SIGTERM exits 0" || fail "SIGTERM exits 0" "exit $status, $(head -c 300 "$tmp/serve.err")"
if grep -v "armrehab: warning: realtime:" "$tmp/serve.err" | grep -q .; then
  fail "nothing unexpected on stderr" "$(head -c 300 "$tmp/serve.err")"
else
  pass "nothing unexpected on stderr"
fi
finish
