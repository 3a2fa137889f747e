-- wrk script: POSTs the JSON body in $ENGRAM_BODY with the bearer token in
-- $ENGRAM_TOKEN over keep-alive connections, and prints one machine-readable
-- line at the end (requests/s, p50, p99 in ms, errors) for server_load.sh.
local f = assert(io.open(os.getenv("ENGRAM_BODY"), "rb"))
wrk.method = "POST"
wrk.body = f:read("*a")
f:close()
wrk.headers["Content-Type"] = "application/json"
wrk.headers["Authorization"] = "Bearer " .. os.getenv("ENGRAM_TOKEN")

function done(summary, latency, requests)
  local seconds = summary.duration / 1e6
  local e = summary.errors
  io.write(string.format(
    "RESULT requests=%d rps=%.1f p50_ms=%.2f p99_ms=%.2f max_ms=%.2f " ..
    "non2xx=%d socket_errors=%d\n",
    summary.requests, summary.requests / seconds,
    latency:percentile(50) / 1000, latency:percentile(99) / 1000,
    latency.max / 1000, e.status, e.connect + e.read + e.write + e.timeout))
end
