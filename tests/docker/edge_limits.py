#!/usr/bin/env python3
"""The edge limits of docker/nginx-limits.conf and docker/nginx-limits-server.conf, through a
real nginx in front of a real tensepose-server (tests/docker/run.sh starts both). Python 3
standard library. Run it after the normal session (tests/docker/proxy_session.py): the creation
flood uses up this address's session-creation burst at nginx.

  edge_limits.py --proxy HOST:PORT [--http-threads N]

  1. A body over client_max_body_size (64 MiB) is 413 payload_too_large from nginx, answered
     from the Content-Length before any byte of the body is sent.
  2. A flood of session creations from one address: past the burst nginx answers 429
     rate_limited with Retry-After (its JSON, not the server's: the server's own limit is
     looser), while the first ones reach the server.
  3. Slow-header clients, more of them than the server's --http-threads, each sending one
     header line a second for 30 s: /health through nginx answers meanwhile, and nginx cuts
     every one of them (client_header_timeout) before its header is complete.

No assertion on how long anything takes; every wait has a deadline.
"""
import argparse
import http.client
import json
import socket
import sys
import threading

failures = []


def expect(ok, what):
    print(f"{'ok  ' if ok else 'FAIL'}  {what}")
    if not ok:
        failures.append(what)
    return ok


def raw_response(sock):
    """Reads one HTTP response (status, headers, body) from a socket, or None when it closes."""
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = sock.recv(65536)
        if not chunk:
            return None
        data += chunk
    head, body = data.split(b"\r\n\r\n", 1)
    lines = head.decode("latin-1").split("\r\n")
    headers = {k.strip().lower(): v.strip() for k, v in (l.split(":", 1) for l in lines[1:])}
    length = int(headers.get("content-length", "0"))
    while len(body) < length:
        chunk = sock.recv(65536)
        if not chunk:
            break
        body += chunk
    return int(lines[0].split()[1]), headers, body


def error_code(body):
    try:
        return json.loads(body)["error"]["code"]
    except (ValueError, KeyError, TypeError):
        return None


def oversized_body(host, port):
    with socket.create_connection((host, port), timeout=20) as s:
        s.sendall(b"POST /api/v1/sessions HTTP/1.1\r\nHost: edge\r\n"
                  b"Content-Type: application/octet-stream\r\nContent-Length: 67108865\r\n\r\n")
        r = raw_response(s)
    expect(r is not None and r[0] == 413 and error_code(r[2]) == "payload_too_large"
           and b"proxy" in r[2],
           f"a 64 MiB + 1 body is 413 payload_too_large from nginx before it is sent ({r and r[0]})")


def creation_flood(host, port, count=30):
    statuses, limited = [], 0
    conn = http.client.HTTPConnection(host, port, timeout=20)
    for _ in range(count):
        # Not a valid creation: what reaches the server is refused there at once (400).
        conn.request("POST", "/api/v1/sessions", body=b"{}",
                     headers={"Content-Type": "application/json"})
        resp = conn.getresponse()
        body = resp.read()
        statuses.append(resp.status)
        if (resp.status == 429 and error_code(body) == "rate_limited" and b"proxy" in body
                and resp.getheader("Retry-After") is not None):
            limited += 1
        if resp.getheader("Connection", "").lower() == "close":
            conn.close()
            conn = http.client.HTTPConnection(host, port, timeout=20)
    conn.close()
    passed = sum(1 for s in statuses if s != 429)
    # burst 10 + 1 at 60/min: at most a few more pass while the flood lasts.
    expect(limited >= count // 2 and passed >= 1,
           f"{count} session creations at once: {limited} are nginx's 429 rate_limited with "
           f"Retry-After, {passed} reached the server (statuses {sorted(set(statuses))})")


def slow_headers(host, port, clients, lines=30):
    cut = [False] * clients
    ready = threading.Barrier(clients + 1)

    def slow(i):
        try:
            s = socket.create_connection((host, port), timeout=5)
        except OSError:
            ready.wait()
            return
        s.sendall(b"GET /api/v1/health HTTP/1.1\r\nHost: edge\r\n")
        ready.wait()
        try:
            for n in range(lines):
                s.sendall(f"X-Slow-{n}: 1\r\n".encode())
                # recv waits up to a second: b"" (or an error) means nginx closed the connection.
                s.settimeout(1.0)
                try:
                    if s.recv(4096) == b"":
                        cut[i] = True
                        return
                except socket.timeout:
                    pass
            s.sendall(b"\r\n")  # not cut: the header completes after `lines` seconds
        except OSError:
            cut[i] = True
        finally:
            s.close()

    threads = [threading.Thread(target=slow, args=(i,)) for i in range(clients)]
    for t in threads:
        t.start()
    ready.wait()
    conn = http.client.HTTPConnection(host, port, timeout=20)
    conn.request("GET", "/api/v1/health")
    resp = conn.getresponse()
    resp.read()
    conn.close()
    expect(resp.status == 200,
           f"/health through nginx answers {resp.status} while {clients} slow-header clients wait")
    for t in threads:
        t.join(lines + 10)
    expect(all(cut), f"nginx cut {sum(cut)} of {clients} slow-header clients before their "
                     f"header was complete ({lines} lines at one a second)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--proxy", required=True, help="HOST:PORT of nginx")
    ap.add_argument("--http-threads", type=int, default=8, help="the server's --http-threads")
    a = ap.parse_args()
    host, port = a.proxy.rsplit(":", 1)
    port = int(port)
    oversized_body(host, port)
    creation_flood(host, port)
    slow_headers(host, port, a.http_threads + 4)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
