#!/usr/bin/env python3
"""Replication lag of two engramd replicas of one knowledge base
(bench/fleet_load.sh, docs/performance.md "Fleet").

  bench/replication_lag.py URL_A URL_B TOKEN BODY [N]

Teaches BODY N times (default 200) through replica A, one at a time; after
each acknowledged teach, asks replica B for GET /readyz with
X-Engram-After-Change set to the teach's X-Engram-Change, which B answers
once it has applied that change. The lag of one teach is the time from its
acknowledgement by A to B's answer (one loopback round trip included).
Prints one line: n, p50, p99 and max in milliseconds.
"""
import http.client
import sys
import time
import urllib.parse


def connect(url):
    u = urllib.parse.urlsplit(url)
    return http.client.HTTPConnection(u.hostname, u.port, timeout=30)


def main():
    url_a, url_b, token, body_path = sys.argv[1:5]
    n = int(sys.argv[5]) if len(sys.argv) > 5 else 200
    body = open(body_path, "rb").read()
    a, b = connect(url_a), connect(url_b)
    headers = {"Authorization": "Bearer " + token,
               "Content-Type": "application/json"}
    lags = []
    for i in range(n):
        a.request("POST", "/v1/categories/lag_probe/views", body, headers)
        r = a.getresponse()
        r.read()
        acknowledged = time.perf_counter()
        if r.status != 201:
            sys.exit(f"teach answered {r.status}")
        change = r.getheader("X-Engram-Change")
        b.request("GET", "/readyz", headers={"X-Engram-After-Change": change})
        w = b.getresponse()
        w.read()
        applied = time.perf_counter()
        if w.status != 200:
            sys.exit(f"replica B answered {w.status} for change {change}")
        lags.append((applied - acknowledged) * 1e3)
        if (i + 1) % 50 == 0:
            print(f"  {i + 1}/{n} teaches", file=sys.stderr)
    lags.sort()
    pick = lambda q: lags[min(len(lags) - 1, int(q * len(lags)))]
    print(f"n={n} p50_ms={pick(0.5):.2f} p99_ms={pick(0.99):.2f} "
          f"max_ms={lags[-1]:.2f}")


if __name__ == "__main__":
    main()
