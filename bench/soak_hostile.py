"""The hostile clients of bench/soak.py: each a thread that, until `stop`
is set, sends what a broken or malicious client sends (a head a byte a
second, bodies beyond the body limit, malformed JSON, broken PCD bodies,
more connections from one address than allowed) on raw sockets from its own
loopback address, and counts what engramd answered in `stats` (an answer,
a cut-off, or "down" while engramd was killed)."""

import base64
import collections
import json
import select
import socket
import struct
import time

def raw_exchange(server, address, payload_parts, delay=0.0, timeout=30):
    """Sends the parts on a fresh socket (`delay` seconds apart) and reads
    the answer: (status or None, what happened)."""
    gen, up, port = server.snapshot()
    s = socket.socket()
    s.settimeout(timeout)
    try:
        s.bind((address, 0))
        s.connect(("127.0.0.1", port))
        cut = None
        for part in payload_parts:
            try:
                s.sendall(part)
            except (BrokenPipeError, ConnectionResetError):
                cut = "cut off while sending"
                break
            if delay and select.select([s], [], [], delay)[0]:
                break  # answered (or closed) before the head was done
        data = b""
        try:
            while b"\r\n" not in data:
                chunk = s.recv(4096)
                if not chunk:
                    break
                data += chunk
        except ConnectionResetError:
            pass
        except socket.timeout:
            return None, "no answer within %d s" % timeout
        if data.startswith(b"HTTP/1."):
            return int(data.split()[1]), "answered"
        return None, cut or "closed without an answer"
    except OSError as e:
        if server.changed_since(gen) or not up:
            return None, "down"
        return None, "connection error " + type(e).__name__
    finally:
        s.close()


def judge(stats, server, kind, result, gen):
    status, what = result
    if what == "down" or (status is None and server.changed_since(gen)):
        stats.error("down")
        stats.outcome(kind, "server down")
        return
    stats.outcome(kind, str(status) if status else what)
    if status is not None:
        stats.answer("hostile " + kind, status, 0.0)
        if status >= 500 and status != 503:
            stats.note_unexpected("hostile " + kind, status, "")


def slow_head(server, stats, stop, address, rng, tokens):
    head = (b"POST /v1/recognize HTTP/1.1\r\nHost: 127.0.0.1\r\n"
            b"Authorization: Bearer " + tokens["reader"].encode() +
            b"\r\nX-Slow: " + b"a" * 200)
    while not stop.is_set():
        gen = server.snapshot()[0]
        t = time.monotonic()
        result = raw_exchange(server, address,
                              [head[i:i + 1] for i in range(len(head))],
                              delay=1.0, timeout=40)
        judge(stats, server, "slow_head", result, gen)
        if result[0] is not None:
            stats.outcome("slow_head", "answered after %d s"
                          % round(time.monotonic() - t))
        stop.wait(1)


def request_bytes(method, path, token, body, chunked=False,
                  content_type="application/json"):
    head = (f"{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n"
            f"Authorization: Bearer {token}\r\nContent-Type: {content_type}\r\n")
    if chunked:
        parts = [(head + "Transfer-Encoding: chunked\r\n\r\n").encode()]
        for i in range(0, len(body), 65536):
            piece = body[i:i + 65536]
            parts.append(b"%x\r\n" % len(piece) + piece + b"\r\n")
        return parts + [b"0\r\n\r\n"]
    return [(head + f"Content-Length: {len(body)}\r\n\r\n").encode(), body]


def oversized(server, stats, stop, address, rng, tokens, max_body):
    filler = b'{"cloud": {"frame": "x", "points": [' + b"[0,0,0]," * (
        3 * max_body // 8) + b"[0,0,0]]}}"
    while not stop.is_set():
        chunked = rng.random() < 0.5
        kind = "oversized_chunked" if chunked else "oversized_length"
        gen = server.snapshot()[0]
        judge(stats, server, kind, raw_exchange(
            server, address, request_bytes(
                "POST", "/v1/categories/big/views", tokens["teacher"], filler,
                chunked)), gen)
        stop.wait(rng.uniform(0.5, 2))


def malformed_bodies(tokens, ok_cloud):
    t, r = tokens["teacher"], tokens["r1"]
    return [
        ("POST", "/v1/recognize", t, b'{"cloud": {"points": [[0,0,0],[1,1'),
        ("POST", "/v1/recognize", t, b'{"cloud": 5}'),
        ("POST", "/v1/recognize", t, b"[" * 200000),
        ("POST", "/v1/recognize", t, b'{"cloud": {"points": [[1e999,0,0],'
                                     b'[0,0,0],[1,1,1]]}}'),
        ("POST", "/v1/recognize", t, b"\xff\xfe\x00garbage"),
        ("POST", "/v1/recognize", t, b""),
        ("POST", "/v1/recognize", t, json.dumps(
            {"cloud": ok_cloud, "bogus": 1}).encode()),
        ("POST", "/v1/recognize", t, json.dumps(
            {"cloud": ok_cloud, "top": 1000}).encode()),
        ("POST", "/v1/recognize", t, b'{"cloud": {"encoding": "xyz32", '
                                     b'"data": "!!not base64!!"}}'),
        ("POST", "/v1/recognize", t, b'{"cloud": {"encoding": "xyz32", '
                                     b'"data": "AAAAAAAAAAAAAA=="}}'),
        ("POST", "/v1/categories/" + "x" * 65 + "/views", t,
         json.dumps({"cloud": ok_cloud}).encode()),
        ("POST", "/v1/affordances/Unknown/views", t,
         json.dumps({"cloud": ok_cloud}).encode()),
        ("POST", "/v1/categories/mug/views", tokens["reader"],
         json.dumps({"cloud": ok_cloud}).encode()),
        ("POST", "/v1/categories/mug/views", "not-a-token",
         json.dumps({"cloud": ok_cloud}).encode()),
        ("POST", "/v1/grasps", t, json.dumps(
            {"cloud": ok_cloud, "affordance": "a", "pose": {
                "position": [0, 0, 0], "orientation": [0, 0, 0, 3]}}).encode()),
        ("POST", "/v1/robots/r1/scenes", r, b'{"cloud": {"encoding": "xyz32",'
                                            b' "data": "", "width": 640, '
                                            b'"height": 480}}'),
        ("POST", "/v1/import", t, b'{"format": "engram-knowledge", '
                                  b'"version": 1, "views": [{"category": 3}]}'),
        ("POST", "/v1/import", t, b'{"format": "nope"}'),
        ("GET", "/v1/categories/../../etc/passwd", t, None),
        ("GET", "/v1/categories/box_small/views?limit=-1", t, None),
        ("GET", "/v1/audit?limit=999999999999999999999", t, None),
        ("DELETE", "/v1/categories/box_small", t, None),  # teacher: 403
    ]


PCD_HEAD = ("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
            "WIDTH {w}\nHEIGHT {h}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\n"
            "DATA {d}\n")


def broken_pcds():
    def head(w, h, n, d):
        return PCD_HEAD.format(w=w, h=h, n=n, d=d).encode()
    return [
        head(100000000, 1, 100000000, "binary") + b"\x00" * 120,
        head(3, 1, 3, "binary") + b"\x00" * 7,
        head(3, 1, 3, "ascii") + b"1 2 three\n4 5 6\n",
        head(4, 1, 4, "binary_compressed") + struct.pack("<II", 10**9, 48)
        + b"\x00" * 16,
        head(4, 1, 4, "binary_compressed") + struct.pack("<II", 8, 10**9)
        + b"\x1f" * 8,
        b"not a pcd file at all\n" * 10,
        head(3, 2, 3, "ascii") + b"0 0 0\n1 1 1\n2 2 2\n",
        head(3, 1, 3, "ascii") + b"nan nan nan\ninf 0 0\n0 0 0\n",
        (PCD_HEAD.replace("FIELDS x y z", "FIELDS x y z _ COLUMNS x")
         .format(w=3, h=1, n=3, d="ascii")).encode() + b"0 0 0\n" * 3,
    ]


def malformed(server, stats, stop, address, rng, tokens, ok_cloud):
    bodies = malformed_bodies(tokens, ok_cloud)
    pcds = broken_pcds()
    while not stop.is_set():
        if rng.random() < 0.6:
            method, path, token, body = rng.choice(bodies)
            kind = "malformed"
        else:
            pcd = rng.choice(pcds)
            kind = "broken_pcd"
            method, token = "POST", tokens["teacher"]
            if rng.random() < 0.5:
                path = "/v1/recognize"
                body = json.dumps({"cloud": {"encoding": "pcd",
                                             "data": base64.b64encode(pcd).decode()}}).encode()
            else:
                path, token = "/v1/robots/r2/scenes", tokens["r2"]
                body = json.dumps({"cloud": {"encoding": "pcd",
                                             "data": base64.b64encode(pcd).decode()}}).encode()
        if body is None:
            parts = [(f"{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                      f"Authorization: Bearer {token}\r\n\r\n").encode()]
        else:
            parts = request_bytes(method, path, token, body)
        gen = server.snapshot()[0]
        result = raw_exchange(server, address, parts)
        judge(stats, server, kind, result, gen)
        if result[0] is not None and result[0] < 400:
            stats.note_unexpected(kind, result[0], f"{method} {path}")
        stop.wait(rng.uniform(0.05, 0.3))


def flood(server, stats, stop, address, rng, count=40):
    """Opens `count` connections at once from one address and reads what
    each got before sending anything."""
    while not stop.wait(rng.uniform(2, 6)):
        gen, up, port = server.snapshot()
        socks, refused = [], collections.Counter()
        try:
            for _ in range(count):
                s = socket.socket()
                s.settimeout(3)
                s.bind((address, 0))
                s.connect(("127.0.0.1", port))
                socks.append(s)
            time.sleep(1.5)  # the refusals are written by busy workers
            for s in socks:
                s.setblocking(False)
                try:
                    data = s.recv(4096)
                    refused[int(data.split()[1]) if data.startswith(b"HTTP")
                            else "closed"] += 1
                except BlockingIOError:
                    refused["open"] += 1
                except OSError:
                    refused["reset"] += 1
        except OSError:
            pass
        finally:
            for s in socks:
                s.close()
        if server.changed_since(gen):
            stats.error("down")
            stats.outcome("flood", "server down")
            continue
        for what, n in refused.items():
            stats.outcome("flood", f"{what} x{n}" if what != 429 else "429")
            if isinstance(what, int):
                for _ in range(n):
                    stats.answer("hostile flood", what, 0.0)
        stats.outcome("flood", "rounds")
