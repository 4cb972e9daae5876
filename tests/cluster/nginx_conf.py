#!/usr/bin/env python3
"""Writes an nginx main configuration that runs docker/nginx-cluster.conf unchanged except for
where it connects and listens: each replica's compose address (replicaN:8080 for HTTP,
replicaN:8081 for the WebSocket) becomes that replica's loopback ports, and `listen` a free
loopback port. Everything nginx writes goes to PREFIX_DIR (as tests/docker/nginx_test_conf.py
does for the single-server docker/nginx.conf, whose functions this uses).

  nginx_conf.py CLUSTER_CONF PREFIX_DIR PROXY_PORT replica0=HTTP:WS replica1=HTTP:WS ...
Fails when a replica named on the command line has no server line in the file, or when a
server line still names a compose host afterwards.
"""
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docker"))
from nginx_test_conf import rewrite_listen, write_prefix  # noqa: E402

COMPOSE_PORTS = {"8080": 0, "8081": 1}  # the replicas' --port and --ws-port in docker/compose.yml


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    source, prefix, proxy_port = sys.argv[1:4]
    ports = {}
    for arg in sys.argv[4:]:
        m = re.fullmatch(r"([\w-]+)=(\d+):(\d+)", arg)
        if not m:
            sys.exit(f"nginx_conf: bad replica argument {arg!r} (expected NAME=HTTP_PORT:WS_PORT)")
        ports[m.group(1)] = (m.group(2), m.group(3))
    with open(source, encoding="utf-8") as f:
        conf = f.read()
    seen = set()

    def loopback(m):
        name, port = m.group(2), m.group(3)
        if name not in ports or port not in COMPOSE_PORTS:
            return m.group(0)
        seen.add(name)
        return f"{m.group(1)}127.0.0.1:{ports[name][COMPOSE_PORTS[port]]}"

    conf = re.sub(r"^(\s*server\s+)([\w-]+):(\d+)", loopback, conf, flags=re.M)
    missing = sorted(set(ports) - seen)
    if missing:
        sys.exit(f"nginx_conf: no upstream server for {missing} in {source}")
    left = re.findall(r"^\s*server\s+([A-Za-z][\w-]*):\d+", conf, re.M)
    if left:
        sys.exit(f"nginx_conf: upstream servers still name compose hosts {sorted(set(left))}")
    conf = rewrite_listen(conf, proxy_port, source)
    write_prefix(prefix, conf, "docker/nginx-cluster.conf", source)


if __name__ == "__main__":
    main()
