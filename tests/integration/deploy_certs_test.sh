#!/usr/bin/env bash
# deploy.certs: the compose `certs` script (deploy/certs/exs2d-certs) makes material that real services accept
# for mutual TLS and bearer tokens, exactly as docker-compose.yml wires it, on loopback:
#   - the script is idempotent (a second run changes no file) and keeps the CA key out of the services' reach;
#   - the orchestrator, started with server TLS + client CA + require_client_cert + a token file (the settings
#     compose gives the inner services), answers a health check over TLS with a client certificate from that CA
#     (exs2d_health_probe) and a ListTasks call with that certificate and the token (exs2dctl);
#   - it refuses: no client certificate, a certificate from another CA, plaintext, a wrong server name, and
#     (at the RPC, UNAUTHENTICATED = code 16) a call without a token or with a wrong one;
#   - a certificate whose SAN is a compose service name with an underscore (arm_gateway) verifies under that
#     name, as the orchestrator's channel to arm_gateway:50054 checks it.
#
#   tests/integration/deploy_certs_test.sh <build_dir>      (ctest -R deploy.certs)
# Exit 0 when every check passes, 1 otherwise.
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="$(cd "${1:?usage: deploy_certs_test.sh <build_dir>}" && pwd)"
PROBE="$BUILD/bin/exs2d_health_probe"
CTL="$BUILD/bin/exs2dctl"
SERVER="$BUILD/bin/exs2d_orchestrator"
CERTS="$ROOT/deploy/certs/exs2d-certs"
for binary in "$PROBE" "$CTL" "$SERVER"; do
  [[ -x "$binary" ]] || { echo "FAIL: $binary is not built"; exit 1; }
done

TMP="$(mktemp -d)"
server_pid=""
cleanup() {
  if [[ -n "$server_pid" ]]; then kill "$server_pid" 2>/dev/null; wait "$server_pid" 2>/dev/null; fi
  rm -rf "$TMP"
}
trap cleanup EXIT

failures=0
pass() { echo "ok: $*"; }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect_rc <expected> <what> <command...>: runs the command, compares its exit status.
expect_rc() {
  local expected="$1" what="$2"
  shift 2
  "$@" >"$TMP/out" 2>&1
  local rc=$?
  if [[ "$rc" == "$expected" ]]; then pass "$what (exit $rc)"; else fail "$what: exit $rc, expected $expected: $(tail -n 3 "$TMP/out")"; fi
}

# --- the script ---------------------------------------------------------------------------------------------
tls="$TMP/tls"
make_certs() {
  "$CERTS" --out "$tls" --days 2 \
    --server orchestrator=orchestrator,localhost,127.0.0.1 --server arm_gateway=arm_gateway,localhost \
    --client orchestrator-client --token api --token internal "$@"
}
make_certs >"$TMP/first.log" 2>&1 || { cat "$TMP/first.log"; echo "FAIL: exs2d-certs"; exit 1; }
for f in ca.crt private/ca.key orchestrator.crt orchestrator.key arm_gateway.crt arm_gateway.key \
  orchestrator-client.crt orchestrator-client.key api.token internal.token; do
  [[ -s "$tls/$f" ]] || fail "exs2d-certs did not make $f"
done
(cd "$tls" && find . -type f ! -name '*.srl' -print0 | sort -z | xargs -0 sha256sum) >"$TMP/before"
make_certs >"$TMP/second.log" 2>&1 || fail "second exs2d-certs run failed: $(cat "$TMP/second.log")"
(cd "$tls" && find . -type f ! -name '*.srl' -print0 | sort -z | xargs -0 sha256sum) >"$TMP/after"
if cmp -s "$TMP/before" "$TMP/after" && grep -q "0 file(s) made" "$TMP/second.log"; then
  pass "a second run keeps every file"
else
  fail "a second run changed files: $(diff "$TMP/before" "$TMP/after" | head -5)"
fi
[[ "$(stat -c %a "$tls/private")" == 700 && "$(stat -c %a "$tls/private/ca.key")" == 600 ]] &&
  pass "CA key private (700/600)" || fail "CA key permissions: $(stat -c '%a %n' "$tls/private" "$tls/private/ca.key")"
[[ "$(wc -c <"$tls/api.token")" == 65 && "$(grep -cE '^[0-9a-f]{64}$' "$tls/api.token")" == 1 ]] &&
  pass "api.token is 32 random bytes in hex" || fail "api.token is not one 64-hex-digit line"
cmp -s "$tls/api.token" "$tls/internal.token" && fail "api.token and internal.token are the same"
openssl verify -CAfile "$tls/ca.crt" "$tls/orchestrator.crt" "$tls/arm_gateway.crt" "$tls/orchestrator-client.crt" \
  >"$TMP/out" 2>&1 && pass "certificates verify against ca.crt" || fail "openssl verify: $(cat "$TMP/out")"
# --export: one folder per service with ca.crt and only the files named; kept on a re-run, strays removed,
# a file that was never made refused.
export_certs() {
  make_certs --export "$TMP/export/arm_gateway=arm_gateway.crt,arm_gateway.key,internal.token" \
    --export "$TMP/export/orchestrator=orchestrator.crt,orchestrator.key,orchestrator-client.crt,orchestrator-client.key,api.token,internal.token"
}
export_certs >"$TMP/export.log" 2>&1 || fail "exs2d-certs --export: $(cat "$TMP/export.log")"
[[ "$(cd "$TMP/export/arm_gateway" && ls | tr '\n' ' ')" == "arm_gateway.crt arm_gateway.key ca.crt internal.token " ]] &&
  pass "the gateway's folder holds ca.crt, its own certificate and key and internal.token only" ||
  fail "the gateway's folder holds: $(ls -A "$TMP/export/arm_gateway" | tr '\n' ' ')"
[[ ! -e "$TMP/export/arm_gateway/api.token" && ! -e "$TMP/export/orchestrator/private" ]] ||
  fail "an exported folder holds the API token or the CA key"
cmp -s "$tls/orchestrator-client.key" "$TMP/export/orchestrator/orchestrator-client.key" &&
  [[ "$(stat -c %a "$TMP/export/orchestrator/orchestrator-client.key")" == 600 &&
    "$(stat -c %a "$TMP/export/orchestrator/ca.crt")" == 644 ]] &&
  pass "exported files equal the originals (keys 600, certificates 644)" || fail "exported copies differ or have other modes"
touch "$TMP/export/arm_gateway/coordinator.key"
(cd "$TMP/export" && find . -type f ! -name coordinator.key -print0 | sort -z | xargs -0 sha256sum) >"$TMP/export-before"
export_certs >"$TMP/export2.log" 2>&1 || fail "second exs2d-certs --export: $(cat "$TMP/export2.log")"
(cd "$TMP/export" && find . -type f -print0 | sort -z | xargs -0 sha256sum) >"$TMP/export-after"
if cmp -s "$TMP/export-before" "$TMP/export-after" && ! grep -q "^exs2d-certs: exported" "$TMP/export2.log"; then
  pass "a second export rewrites nothing and removes a file not exported"
else
  fail "a second export: $(diff "$TMP/export-before" "$TMP/export-after" | head -3) $(head -3 "$TMP/export2.log")"
fi
expect_rc 1 "exporting a file that was never made" "$CERTS" --out "$tls" --export "$TMP/export/x=nothing.key"
expect_rc 1 "exporting into --out itself" "$CERTS" --out "$tls" --export "$tls/sub=api.token"

# A second, unrelated CA: its client certificate must be refused.
"$CERTS" --out "$TMP/other" --client intruder >/dev/null 2>&1 || fail "exs2d-certs (other CA)"

# --- a real server with those files -------------------------------------------------------------------------
# start_server <server certificate name>: the orchestrator on 127.0.0.1:0 with mutual TLS required and api.token.
start_server() {
  local cert="$1"
  (
    cd "$ROOT" &&
      exec env EXS2D_ORCHESTRATOR_SERVER_HOST=127.0.0.1 EXS2D_ORCHESTRATOR_SERVER_PORT=0 \
        EXS2D_ORCHESTRATOR_SERVER_METRICS_PORT=0 EXS2D_ORCHESTRATOR_STORE_PATH="$TMP/tasks-$cert.db" \
        EXS2D_ORCHESTRATOR_RECORDING_ENABLED=false \
        EXS2D_ORCHESTRATOR_SERVER_TLS_CERT_FILE="$tls/$cert.crt" \
        EXS2D_ORCHESTRATOR_SERVER_TLS_KEY_FILE="$tls/$cert.key" \
        EXS2D_ORCHESTRATOR_SERVER_TLS_CLIENT_CA_FILE="$tls/ca.crt" \
        EXS2D_ORCHESTRATOR_SERVER_TLS_REQUIRE_CLIENT_CERT=true \
        EXS2D_ORCHESTRATOR_SERVER_AUTH_TOKEN_FILE="$tls/api.token" \
        "$SERVER" --config services/orchestrator/config.yaml
  ) >"$TMP/server-$cert.log" 2>&1 &
  server_pid=$!
  address=""
  for _ in $(seq 1 300); do
    address="$(sed -n 's/^EXS2D_LISTENING //p' "$TMP/server-$cert.log" | head -n 1)"
    [[ -n "$address" ]] && return 0
    kill -0 "$server_pid" 2>/dev/null || break
    sleep 0.1
  done
  echo "FAIL: the orchestrator did not start with $cert.crt:"
  tail -n 20 "$TMP/server-$cert.log"
  exit 1
}
stop_server() {
  kill "$server_pid" 2>/dev/null
  wait "$server_pid" 2>/dev/null
  server_pid=""
}

start_server orchestrator
port="${address##*:}"
grep -q "tls: on, client certificates: required, token auth: on" "$TMP/server-orchestrator.log" &&
  pass "server reports TLS on, client certificates required, token auth on" ||
  fail "server log does not report mutual TLS and token auth: $(grep -m1 'listening' "$TMP/server-orchestrator.log")"

ca=(--tls_ca="$tls/ca.crt")
client=(--tls_cert="$tls/orchestrator-client.crt" --tls_key="$tls/orchestrator-client.key")
intruder=(--tls_cert="$TMP/other/intruder.crt" --tls_key="$TMP/other/intruder.key")
probe() { "$PROBE" --addr="127.0.0.1:$port" --timeout_s=3 "$@"; }

expect_rc 0 "health over mutual TLS with the client certificate" probe "${ca[@]}" "${client[@]}" --tls_server_name=localhost
expect_rc 0 "health over mutual TLS, server checked by its IP SAN" probe "${ca[@]}" "${client[@]}"
expect_rc 0 "the service's own certificate works as a client certificate (compose/k8s probes)" \
  probe "${ca[@]}" --tls_cert="$tls/arm_gateway.crt" --tls_key="$tls/arm_gateway.key"
expect_rc 2 "refused without a client certificate" probe "${ca[@]}" --tls_server_name=localhost
expect_rc 2 "refused with a client certificate from another CA" probe "${ca[@]}" "${intruder[@]}"
expect_rc 2 "refused in plaintext" probe
expect_rc 2 "refused when the server name does not match (coordinator)" \
  probe "${ca[@]}" "${client[@]}" --tls_server_name=coordinator

ctl() { "$CTL" list --address="127.0.0.1:$port" --page_size=1 "$@"; }
expect_rc 0 "ListTasks with the client certificate and the token" ctl "${ca[@]}" "${client[@]}" --token="$(cat "$tls/api.token")"
ctl "${ca[@]}" "${client[@]}" >"$TMP/out" 2>&1
grep -q "(code 16)" "$TMP/out" && pass "ListTasks without a token: UNAUTHENTICATED" ||
  fail "ListTasks without a token was not UNAUTHENTICATED: $(cat "$TMP/out")"
ctl "${ca[@]}" "${client[@]}" --token="$(cat "$tls/internal.token")" >"$TMP/out" 2>&1
grep -q "(code 16)" "$TMP/out" && pass "ListTasks with the inner services' token: UNAUTHENTICATED" ||
  fail "ListTasks with internal.token was not UNAUTHENTICATED: $(cat "$TMP/out")"
ctl "${ca[@]}" --token="$(cat "$tls/api.token")" >"$TMP/out" 2>&1
if grep -q "(code 14)" "$TMP/out"; then pass "ListTasks with the token but no client certificate: UNAVAILABLE"
else fail "ListTasks without a client certificate was not refused at the handshake: $(cat "$TMP/out")"; fi
stop_server

# A compose service name with an underscore as the verified server name.
start_server arm_gateway
port="${address##*:}"
expect_rc 0 "server name arm_gateway (underscore) verifies" probe "${ca[@]}" "${client[@]}" --tls_server_name=arm_gateway
expect_rc 2 "server name arm-gateway does not match arm_gateway's certificate" \
  probe "${ca[@]}" "${client[@]}" --tls_server_name=arm-gateway
stop_server

if [[ "$failures" -gt 0 ]]; then
  echo "deploy.certs: $failures check(s) failed"
  exit 1
fi
echo "deploy.certs: every check passed"
