#!/usr/bin/env bash
# End-to-end checks of `armrehab serve`: the bind guard, the token file, static files, the study
# API with and without the token, a WebSocket session (python3 standard library client: refused
# without the token, hello and telemetry with it, an error reply that keeps the connection, an
# e-stop), and SIGTERM ending in a protective stop and exit 0.
# Usage: ARMREHAB=path/to/armrehab bash serve_test.sh
SUITE=serve
source "$(dirname "$0")/lib.sh"

# Refused before anything starts.
expect_error "a non-loopback bind needs --allow-remote" serve --bind 0.0.0.0 --port 0
grep -q -- "--allow-remote" "$tmp/err" && pass "the error names --allow-remote" || fail "the error names --allow-remote"
printf 'shared-token-0123456789\n' >"$tmp/token"
chmod 644 "$tmp/token"
expect_error "a token file readable by others is refused" serve --port 0 --token-file "$tmp/token"
chmod 600 "$tmp/token"
expect_error "a missing web directory is refused" serve --port 0 --web "$tmp/nowhere"

# A web directory of our own.
mkdir -p "$tmp/web/js"
printf '<!doctype html><title>dash</title>\n' >"$tmp/web/index.html"
printf 'export const x = 1;\n' >"$tmp/web/js/app.mjs"
printf 'secret\n' >"$tmp/secret.txt"

# The ABLE (1 kHz) with SCHED_FIFO where allowed: a loaded machine without it may overrun the
# loop often enough that the supervisor refuses to enable (overrun_budget, docs/safety.md).
"$ARMREHAB" serve --robot able --fifo --port 0 --web "$tmp/web" --token-file "$tmp/token" \
  >"$tmp/serve.out" 2>"$tmp/serve.err" &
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
port=$(echo "$url" | sed 's|http://127.0.0.1:\([0-9]*\)/.*|\1|')
token=${url##*token=}
[[ $token == shared-token-0123456789 ]] && pass "the URL carries the token of --token-file" ||
  fail "the URL carries the token of --token-file" "$token"

# get PATH [BEARER]: the status, then the Content-Type, on stdout; the body in $tmp/out. The path
# is sent as it is (no normalisation of "..").
cat >"$tmp/get.py" <<'PY'
import http.client, sys
c = http.client.HTTPConnection("127.0.0.1", int(sys.argv[1]), timeout=10)
c.putrequest("GET", sys.argv[2], skip_accept_encoding=True)
if len(sys.argv) > 3:
    c.putheader("Authorization", "Bearer " + sys.argv[3])
c.endheaders()
r = c.getresponse()
open(sys.argv[4] if len(sys.argv) > 4 else "/dev/null", "wb").write(r.read())
print(r.status)
print(r.getheader("Content-Type"))
PY
get() { python3 "$tmp/get.py" "$port" "$1" "${2:-}" "$tmp/out" 2>&1; }
status_of() { get "$@" | head -n 1; }
[[ $(status_of /) == 200 ]] && pass "GET / is 200" || fail "GET / is 200"
grep -q '<title>dash</title>' "$tmp/out" && pass "GET / serves index.html" || fail "GET / serves index.html"
ctype=$(get /js/app.mjs | tail -n 1)
[[ $ctype == "text/javascript; charset=utf-8" ]] && pass "ES modules are text/javascript" || fail "ES modules are text/javascript" "$ctype"
[[ $(status_of /../secret.txt) == 400 ]] && pass "path traversal is refused" || fail "path traversal is refused"
[[ $(status_of /%2e%2e/secret.txt) == 400 ]] && pass "encoded traversal is refused" || fail "encoded traversal is refused"
[[ $(status_of /api/studies) == 401 ]] && pass "/api/studies without a token is 401" || fail "/api/studies without a token is 401"
[[ $(status_of /api/studies wrong-token-00000000) == 403 ]] &&
  pass "/api/studies with a wrong token is 403" || fail "/api/studies with a wrong token is 403"
[[ $(status_of /api/studies "$token") == 200 ]] && pass "/api/studies with the token is 200" ||
  fail "/api/studies with the token is 200"
check_json "/api/studies with the token lists the (no) studies" 'assert j == {"v": 1, "studies": []}, j'

# The WebSocket, with a client from the standard library.
cat >"$tmp/ws.py" <<'PY'
import base64, json, os, socket, struct, sys

port, token = int(sys.argv[1]), sys.argv[2]

def upgrade(path):
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall((f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
               f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = s.recv(4096)
        if not chunk:
            break
        data += chunk
    head, _, rest = data.partition(b"\r\n\r\n")
    return s, int(head.split()[1]), rest

def send(s, text):
    payload, mask = text.encode(), os.urandom(4)
    n = len(payload)
    head = bytes([0x81]) + (bytes([0x80 | n]) if n < 126 else bytes([0x80 | 126]) + struct.pack(">H", n))
    s.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

class Reader:
    def __init__(self, s, rest):
        self.s, self.buf = s, rest
    def need(self, n):
        while len(self.buf) < n:
            chunk = self.s.recv(65536)
            if not chunk:
                raise EOFError("closed")
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out
    def message(self):
        b0, b1 = self.need(2)
        n = b1 & 0x7F
        if n == 126:
            n = struct.unpack(">H", self.need(2))[0]
        elif n == 127:
            n = struct.unpack(">Q", self.need(8))[0]
        payload = self.need(n)
        return b0 & 0x0F, payload
    def json(self):
        while True:
            op, payload = self.message()
            if op == 1:
                return json.loads(payload)

_, status, _ = upgrade("/ws")
assert status == 401, status
_, status, _ = upgrade("/ws?token=wrong-token-0123456789")
assert status == 403, status
s, status, rest = upgrade(f"/ws?token={token}")
assert status == 101, status
r = Reader(s, rest)
hello = r.json()
assert hello["v"] == 1 and hello["type"] == "hello", hello
assert hello["description"]["robot"] == "able", hello
t = r.json()
assert t["type"] == "telemetry" and t["v"] == 1 and len(t["q"]) == 4, t
for key in ("t", "dq", "tau", "q_r", "p_ee", "cuff_force", "kp", "kd", "state", "trial", "protocol", "lateness_ns"):
    assert key in t, key

def reply():
    while True:
        m = r.json()
        if m["type"] == "reply":
            return m

send(s, "{not json")
m = reply()
assert m["ok"] is False and m["error"]["code"] == "parse_error" and m["id"] is None, m
send(s, json.dumps({"v": 1, "id": 2, "type": "enable"}))
m = reply()
assert m["id"] == 2, m
enabled = m["ok"] is True
if not enabled:
    # The only acceptable refusal: the loop overran on a loaded machine.
    assert "overrun_budget" in m["error"]["reason"], m
    print("enable refused: " + m["error"]["reason"])
send(s, json.dumps({"v": 1, "id": "stop-3", "type": "estop"}))
m = reply()
assert m["id"] == "stop-3" and m["ok"] is True, m
assert m["state"] == ("protective_stop" if enabled else "disabled"), m
if enabled:
    # Reset and enable again, and leave it enabled: the SIGTERM's own e-stop must stop it.
    send(s, json.dumps({"v": 1, "id": 4, "type": "reset"}))
    m = reply()
    assert m["id"] == 4 and m["ok"] is True and m["state"] == "disabled", m
    send(s, json.dumps({"v": 1, "id": 5, "type": "enable"}))
    m = reply()
    enabled = m["ok"] is True
    assert enabled or "overrun_budget" in m["error"]["reason"], m
print("enabled" if enabled else "not enabled")
PY
enabled=no
if msg=$(python3 "$tmp/ws.py" "$port" "$token" 2>&1); then
  pass "WebSocket: refused without the token, telemetry with it, errors keep it up, e-stop ok"
  [[ $(echo "$msg" | tail -n 1) == enabled ]] && enabled=yes
  [[ $enabled == no ]] && echo "note: $(echo "$msg" | head -n 1)"
else
  fail "WebSocket session" "$(echo "$msg" | tail -n 2)"
fi

# SIGTERM: a protective stop, then exit 0.
kill -TERM $pid
wait $pid
status=$?
[[ $status -eq 0 ]] && pass "SIGTERM exits 0" || fail "SIGTERM exits 0" "exit $status, $(head -c 300 "$tmp/serve.err")"
# Enabled before: the e-stop of the stop holds it in protective_stop; never enabled: disabled.
if [[ $enabled == yes ]]; then
  grep -q "stopped, robot protective_stop" "$tmp/serve.out" && pass "the robot ends in protective_stop" ||
    fail "the robot ends in protective_stop" "$(tail -n 2 "$tmp/serve.out")"
else
  grep -q "stopped, robot disabled" "$tmp/serve.out" && pass "the robot ends disabled (never enabled)" ||
    fail "the robot ends disabled" "$(tail -n 2 "$tmp/serve.out")"
fi
# Nothing on stderr but, where SCHED_FIFO is refused, the realtime warning.
if grep -v "armrehab: warning: realtime:" "$tmp/serve.err" | grep -q .; then
  fail "nothing unexpected on stderr" "$(head -c 300 "$tmp/serve.err")"
else
  pass "nothing unexpected on stderr"
fi
finish
