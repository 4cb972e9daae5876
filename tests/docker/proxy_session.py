#!/usr/bin/env python3
"""One posing session through the reverse proxy only (docker/nginx.conf in front of a real
tensepose-server): HTTP and WebSocket on the proxy's single port. Python 3 standard library;
the WebSocket client (RFC 6455) is a small one below.

  proxy_session.py --proxy HOST:PORT --ws-port SERVER_WS_PORT [--timeout SECONDS]

Every wait has a deadline (--timeout) and nothing asserts how long anything took.
"""
import argparse
import base64
import hashlib
import http.client
import json
import os
import socket
import struct
import sys
import time
import urllib.parse

WS_GUID = "258EAFA5-E914-47DA-95CA-C5AB0DC85B11"


class Failure(Exception):
    pass


def expect(ok, what):
    if not ok:
        raise Failure(what)
    print(f"ok    {what}")


# ---- HTTP through the proxy ---------------------------------------------------------------
class Http:
    def __init__(self, host, port, timeout):
        self.host, self.port, self.timeout = host, port, timeout

    def request(self, method, path, body=None, token=None, headers=None):
        conn = http.client.HTTPConnection(self.host, self.port, timeout=self.timeout)
        try:
            h = dict(headers or {})
            data = None
            if body is not None:
                data = json.dumps(body).encode()
                h["Content-Type"] = "application/json"
            if token:
                h["Authorization"] = f"Bearer {token}"
            conn.request(method, path, body=data, headers=h)
            resp = conn.getresponse()
            raw = resp.read()
            return resp.status, {k.lower(): v for k, v in resp.getheaders()}, raw
        finally:
            conn.close()

    def json(self, method, path, body=None, token=None, status=200):
        code, headers, raw = self.request(method, path, body, token)
        if code != status:
            raise Failure(f"{method} {path}: HTTP {code} (expected {status}): {raw[:300]!r}")
        return headers, (json.loads(raw) if raw else None)


# ---- a minimal WebSocket client -----------------------------------------------------------
class WebSocket:
    def __init__(self, url, timeout):
        u = urllib.parse.urlsplit(url)
        if u.scheme != "ws":
            raise Failure(f"stream URL scheme {u.scheme!r} (expected ws)")
        self.sock = socket.create_connection((u.hostname, u.port or 80), timeout=timeout)
        self.buf = b""
        key = base64.b64encode(os.urandom(16)).decode()
        target = u.path + (f"?{u.query}" if u.query else "")
        self.sock.sendall((f"GET {target} HTTP/1.1\r\nHost: {u.netloc}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                           "Sec-WebSocket-Version: 13\r\n\r\n").encode())
        while b"\r\n\r\n" not in self.buf:
            chunk = self.sock.recv(4096)
            if not chunk:
                break
            self.buf += chunk
        head, _, self.buf = self.buf.partition(b"\r\n\r\n")
        lines = head.decode("latin-1").split("\r\n")
        self.status_line = lines[0]
        self.status = int(lines[0].split()[1]) if len(lines[0].split()) > 1 else 0
        self.headers = {}
        for line in lines[1:]:
            k, _, v = line.partition(":")
            self.headers[k.strip().lower()] = v.strip()
        self.body = b""
        if self.status != 101:  # an HTTP answer instead of an upgrade: read its body
            n = int(self.headers.get("content-length", "0"))
            self.body, self.buf = self._read(n) if n else b"", b""
        self.accept_ok = self.headers.get("sec-websocket-accept") == base64.b64encode(
            hashlib.sha1((key + WS_GUID).encode()).digest()).decode()

    def _read(self, n):
        while len(self.buf) < n:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise Failure("WebSocket closed by the peer")
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def _send_frame(self, opcode, payload):
        header = bytes([0x80 | opcode])
        n = len(payload)
        if n < 126:
            header += bytes([0x80 | n])
        elif n < 1 << 16:
            header += bytes([0x80 | 126]) + struct.pack("!H", n)
        else:
            header += bytes([0x80 | 127]) + struct.pack("!Q", n)
        mask = os.urandom(4)
        self.sock.sendall(header + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

    def send_json(self, obj):
        self._send_frame(0x1, json.dumps(obj).encode())

    def recv(self):
        """('text', str) | ('binary', bytes) | ('close', bytes); answers pings."""
        message, kind = b"", None
        while True:
            b0, b1 = self._read(2)
            opcode, n = b0 & 0x0F, b1 & 0x7F
            if b1 & 0x80:
                raise Failure("server frame is masked")
            if n == 126:
                n = struct.unpack("!H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack("!Q", self._read(8))[0]
            payload = self._read(n)
            if opcode == 0x9:
                self._send_frame(0xA, payload)
                continue
            if opcode == 0xA:
                continue
            if opcode == 0x8:
                return "close", payload
            if opcode in (0x1, 0x2):
                kind = "text" if opcode == 0x1 else "binary"
            message += payload
            if b0 & 0x80:
                return kind, (message.decode() if kind == "text" else message)

    def wait_for(self, what, predicate, timeout):
        """Reads messages until predicate(kind, data) is true; returns (kind, data, seen)."""
        deadline = time.monotonic() + timeout
        seen = []
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise Failure(f"no {what} within {timeout} s; received {seen[-8:]}")
            self.sock.settimeout(left)
            try:
                kind, data = self.recv()
            except socket.timeout:
                continue
            if kind == "close":
                raise Failure(f"WebSocket closed while waiting for {what}: {data!r}")
            item = json.loads(data) if kind == "text" else data
            if predicate(kind, item):
                return kind, item, seen
            seen.append(item.get("type") if kind == "text" else f"binary({len(data)})")

    def close(self):
        try:
            self._send_frame(0x8, struct.pack("!H", 1000))
            self.sock.settimeout(5)
            while self.recv()[0] != "close":
                pass
        except (OSError, Failure):
            pass
        finally:
            self.sock.close()


def frame_header(data):
    if len(data) < 44:
        raise Failure(f"binary frame of {len(data)} bytes, shorter than its header")
    magic, version, codec, frame, edit_seq, vertices, length, step, joints, joint_bytes, skin = \
        struct.unpack("<4sHHIIIIdIII", data[:44])
    return {"magic": magic, "version": version, "codec": codec, "frame": frame,
            "edit_seq": edit_seq, "vertices": vertices, "length": length, "step": step,
            "joints": joints, "joint_bytes": joint_bytes, "skin": skin, "total": len(data)}


def check_frame(h, vertices, what):
    expect(h["magic"] == b"TPFR" and h["version"] == 5 and h["codec"] == 4 and h["step"] > 0,
           f"{what}: TPFR header, protocol 5, codec 4, a positive step")
    expect(h["vertices"] == vertices and h["joint_bytes"] == 60 * h["joints"] and
           h["total"] == 44 + h["joint_bytes"] + h["length"],
           f"{what}: {vertices} vertices, length 44 + 60 * {h['joints']} + {h['length']}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--proxy", required=True, help="HOST:PORT of nginx")
    ap.add_argument("--ws-port", type=int, required=True, help="the server's own WebSocket port")
    ap.add_argument("--timeout", type=float, default=20.0)
    args = ap.parse_args()
    host, port = args.proxy.rsplit(":", 1)
    port = int(port)
    t = args.timeout
    api = Http(host, port, t)

    # HTTP: health, the UI and its three.js module, through the proxy.
    headers, health = api.json("GET", "/api/v1/health")
    expect(health.get("status") == "ok" and health.get("protocol") == 5,
           f"GET /api/v1/health via nginx: {health}")
    expect(headers.get("content-type", "").startswith("application/json"), "  ... as application/json")
    code, headers, body = api.request("GET", "/")
    expect(code == 200 and b'<script type="importmap">' in body, "GET / via nginx serves the UI")
    code, _, body = api.request("GET", "/node_modules/three/build/three.module.js")
    expect(code == 200 and len(body) > 1000, "GET three.module.js via nginx (import map target)")

    # A session from a sample; its stream URL is the proxy's.
    _, session = api.json("POST", "/api/v1/sessions", {"sample": "bar"}, status=201)
    sid, token, vertices = session["id"], session["token"], session["vertices"]
    stream = session["stream"]
    u = urllib.parse.urlsplit(stream)
    expect(u.scheme == "ws" and u.hostname == host and u.port == port and u.port != args.ws_port,
           f"stream URL is on the nginx port {port}: {stream.split('?')[0]}?token=...")
    expect(u.path == f"/api/v1/sessions/{sid}/stream" and
           urllib.parse.parse_qs(u.query).get("token") == [token],
           "stream URL carries the session path and token")

    # A wrong token: the server's 404 comes back through the proxy, no upgrade.
    bad = WebSocket(stream.replace(token, "x" * len(token)), t)
    bad.sock.close()
    expect(bad.status == 404 and b'"not_found"' in bad.body,
           f"WebSocket with a wrong token via nginx: {bad.status_line}, not_found, no upgrade")

    # The WebSocket through nginx: hello -> welcome -> current frame (with its joints).
    ws = WebSocket(stream, t)
    expect(ws.status == 101 and ws.accept_ok, f"WebSocket upgrade via nginx: {ws.status_line}")
    try:
        ws.send_json({"type": "hello", "protocol": 5})
        _, welcome, _ = ws.wait_for("welcome", lambda k, m: k == "text" and m.get("type") in
                                    ("welcome", "error"), t)
        expect(welcome.get("type") == "welcome" and welcome.get("session") == sid and
               welcome.get("protocol") == 5 and welcome.get("vertices") == vertices,
               f"welcome for session {sid[:8]}..., {vertices} vertices")
        _, first, _ = ws.wait_for("first binary frame", lambda k, m: k == "binary", t)
        h0 = frame_header(first)
        check_frame(h0, vertices, f"first frame {h0['frame']} (edit_seq {h0['edit_seq']})")

        # PUT /pose through nginx: its frame arrives on the WebSocket through nginx.
        _, skel = api.json("GET", f"/api/v1/sessions/{sid}/skeleton", token=token)
        joints = skel["joints"]
        root, tip = joints[0], joints[-1]
        lifted = [tip["position"][0], tip["position"][1] + 1.0, tip["position"][2]]
        _, posed = api.json("PUT", f"/api/v1/sessions/{sid}/pose", {"joints": [
            {"id": root["id"], "fixed": True, "position": root["position"]},
            {"id": tip["id"], "fixed": True, "position": lifted}]}, token=token)
        seq = posed["edit_seq"]
        expect(seq > h0["edit_seq"], f"PUT /pose via nginx: edit_seq {seq}, frame {posed['frame']}")
        _, frame, seen = ws.wait_for(f"frame with edit_seq >= {seq}", lambda k, m: k == "binary" and
                                     frame_header(m)["edit_seq"] >= seq, t)
        h1 = frame_header(frame)
        check_frame(h1, vertices, f"posed frame {h1['frame']} (edit_seq {h1['edit_seq']})")
        expect(h1["frame"] > h0["frame"] and frame[24:] != first[24:],
               "the posed frame is a new frame with other positions than the first")

        # A pose edit sent on the WebSocket (client -> server through nginx).
        ws_seq = seq + 100
        ws.send_json({"type": "pose", "seq": ws_seq, "pose": {"joints": [
            {"id": tip["id"], "fixed": True, "position": tip["position"]}]}})
        _, frame2, _ = ws.wait_for(f"frame with edit_seq {ws_seq}", lambda k, m: k == "binary" and
                                   frame_header(m)["edit_seq"] >= ws_seq, t)
        h2 = frame_header(frame2)
        check_frame(h2, vertices, f"frame {h2['frame']} for the WebSocket edit seq {ws_seq}")
    finally:
        ws.close()

    code, _, _ = api.request("DELETE", f"/api/v1/sessions/{sid}", token=token)
    expect(code == 204, "DELETE the session via nginx")
    print("proxy_session: a whole session ran through nginx (HTTP and WebSocket on one port)")


if __name__ == "__main__":
    try:
        main()
    except (Failure, OSError, ValueError, KeyError) as e:
        print(f"FAIL  {type(e).__name__}: {e}")
        sys.exit(1)
