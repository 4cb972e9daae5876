"""The cluster part of tests/docker/check_static.py: compose's profile "cluster" (three
replicas on one PostgreSQL, each with its --replica-id, --id-prefix and --store) and
docker/nginx-cluster.conf (the id prefix mapped to a home replica, per replica one HTTP and one
WS upstream with the next replica of the ring as its one backup, the same edge limits as
nginx.conf). check_static.py passes its check() and what it read; see its docstring.

What is checked: each replica's command has the image's ports, a distinct --replica-id equal to
its service name and a distinct one-digit --id-prefix, a --store at the postgres service and the
cluster proxy's stream URL; the nginx map sends every first hex digit of a session id to exactly
one replica and each replica's prefix to itself; per replica one HTTP and one WS upstream with
that replica first and the next replica of the ring as its one backup (each replica is one other's
backup); both locations proxy to the map's name. nginx-cluster.conf includes the same edge limits
the same way, mounted for its service.
"""
import re


def service_blocks(text):
    """{service: its lines} of compose.yml's services section."""
    section = text.split("\nservices:\n", 1)[1].split("\nvolumes:")[0]
    parts = re.split(r"^  (\w[\w-]*):\s*$", section, flags=re.M)
    return {parts[i]: parts[i + 1] for i in range(1, len(parts) - 1, 2)}


def block_list(block, key):
    m = re.search(rf"^(\s+){key}:\s*\n((?:\1\s+- .*\n)+)", block, re.M)
    return [v.strip().strip('"\'') for v in re.findall(r"^\s+- (.*)$", m.group(2), re.M)] if m else []


def check_compose(check, flag_values, default_value, compose_text, image_cmd):
    """The replicas, postgres and the cluster's nginx in compose.yml; returns what the nginx
    checks need: (blocks, replicas, prefixes, cluster_ports, nginx_cluster)."""
    blocks = service_blocks(compose_text)
    replicas = sorted(n for n, b in blocks.items() if re.search(r"^\s+- --store\s*$", b, re.M))
    check(len(replicas) == 3, f"compose has three replicas with --store ({replicas})")
    cluster_ports = re.findall(r'"\$\{TENSEPOSE_CLUSTER_PORT:-(\d+)\}:(\d+)"', compose_text)
    check(len(cluster_ports) == 1, "the cluster's nginx publishes one port (TENSEPOSE_CLUSTER_PORT)")
    prefixes = {}
    for name in replicas:
        block = blocks[name]
        check(re.search(r"^\s+profiles:\s*\[cluster\]", block, re.M) is not None, f"{name} is in profile cluster")
        values = flag_values([default_value(v) for v in block_list(block, "command")])
        for k in ("host", "port", "ws-port", "web"):
            check(values.get(k) == image_cmd.get(k), f"{name} --{k} {values.get(k)} = image CMD")
        check(values.get("replica-id") == name, f"{name} --replica-id {values.get('replica-id')} = its service name")
        prefix = values.get("id-prefix", "")
        check(re.fullmatch(r"[0-9a-f]", prefix) is not None and prefix not in prefixes.values(),
              f"{name} --id-prefix {prefix!r} is one hex digit no other replica has")
        prefixes[name] = prefix
        store = re.fullmatch(r"postgresql://[^@/]+@postgres:5432/\w+", values.get("store", ""))
        check(store is not None, f"{name} --store {values.get('store')!r} is the postgres service")
        m = re.fullmatch(r"wss?://[^/:]+:(\d+)", values.get("public-stream-url", ""))
        check(m is not None and cluster_ports and m.group(1) == cluster_ports[0][0],
              f"{name} --public-stream-url is the cluster proxy's published port")
    check("postgres" in blocks and "image: postgres:15" in blocks.get("postgres", ""), "compose has the postgres:15 service")
    nginx_cluster = next((n for n, b in blocks.items() if "./nginx-cluster.conf:/etc/nginx/conf.d/default.conf" in b), None)
    if check(nginx_cluster is not None, "a compose service mounts docker/nginx-cluster.conf as nginx's default server"):
        deps = re.findall(r"^      (\w[\w-]*):\s*$", blocks[nginx_cluster], re.M)
        check(set(replicas) <= set(deps), f"{nginx_cluster} depends on every replica ({deps})")
    return blocks, replicas, prefixes, cluster_ports, nginx_cluster


def check_routing(check, cluster_conf, replicas, prefixes, image_cmd):
    """nginx-cluster.conf sends a session's API and stream to its home, with the same backup."""
    home_map = re.search(r"map\s+\$uri\s+\$(\w+)\s*\{([^}]*)\}", cluster_conf)
    if check(home_map is not None, "nginx-cluster.conf maps $uri to a replica name"):
        home_var = home_map.group(1)
        rules = re.findall(r"^\s*(~\S+|default)\s+(\w+);", home_map.group(2), re.M)

        def home_of(path):
            for pattern, value in rules:
                if pattern != "default" and re.search(pattern[1:], path):
                    return value
            return dict(rules).get("default")

        session = "/api/v1/sessions/{}f0c9a8e5b7d41c2a6e0f1b2c3d4e5f6"
        for d in "0123456789abcdef":
            check(home_of(session.format(d)) in replicas, f"ids starting with {d} have a replica home ({home_of(session.format(d))})")
            check(home_of(session.format(d) + "/stream") == home_of(session.format(d)),
                  f"ids starting with {d}: the stream has the API's home")
        for name, prefix in prefixes.items():
            check(home_of(session.format(prefix)) == name, f"ids with {name}'s prefix {prefix} go to {name}")
        check(home_of("/api/v1/sessions") not in replicas and home_of("/") not in replicas,
              "requests without a session id are not pinned to one replica")
        cluster_upstreams = {n: re.findall(r"^\s*server\s+([\w-]+):(\d+)([^;]*);", b, re.M)
                             for n, b in re.findall(r"upstream\s+(\w+)\s*\{([^}]*)\}", cluster_conf)}
        for kind, flag in (("http", "port"), ("ws", "ws-port")):
            spread = cluster_upstreams.get(f"{home_of('/')}_{kind}", [])
            check(sorted(h for h, _, _ in spread) == replicas and not any("backup" in o for _, _, o in spread),
                  f"upstream {home_of('/')}_{kind} spreads over all replicas")
            backups = []
            for name in replicas:
                servers = cluster_upstreams.get(f"{name}_{kind}", [])
                hosts = [h for h, _, _ in servers]
                # nginx spreads over several backups round robin: one backup keeps the order fixed.
                check(len(hosts) == 2 and hosts[0] == name and hosts[1] in replicas and hosts[1] != name,
                      f"upstream {name}_{kind} has {name} first and one other replica ({hosts})")
                check(all(p == image_cmd.get(flag) for _, p, _ in servers), f"upstream {name}_{kind} uses --{flag}")
                check(len(servers) == 2 and "backup" not in servers[0][2] and "backup" in servers[1][2],
                      f"upstream {name}_{kind}: the other one is its backup")
                backups += hosts[1:2]
            check(sorted(backups) == replicas, f"{kind} upstreams: every replica is one other's backup ({backups})")
        for name in replicas:
            http = [h for h, _, _ in cluster_upstreams.get(f"{name}_http", [])]
            ws = [h for h, _, _ in cluster_upstreams.get(f"{name}_ws", [])]
            check(http == ws, f"{name}: HTTP and WS fail over in the same order ({http} / {ws})")
        stream_loc = re.search(r"location\s+~\s+(\S+)\s*\{(.*?)\n\s*\}", cluster_conf, re.S)
        if check(stream_loc is not None, "nginx-cluster.conf has a regex location for the stream"):
            check(re.search(stream_loc.group(1), session.format("3") + "/stream") is not None and
                  re.search(stream_loc.group(1), session.format("3") + "/pose") is None,
                  "the cluster's stream location matches /api/v1/sessions/{id}/stream only")
            check(f"proxy_pass http://${{{home_var}}}_ws;" in stream_loc.group(2),
                  "the stream location proxies to the home's WS upstream")
            check(re.search(r"proxy_set_header\s+Upgrade\s+\$http_upgrade", stream_loc.group(2)) is not None,
                  "the cluster's stream location passes the Upgrade header")
        check(re.search(r"location\s+/\s*\{[^}]*proxy_pass http://\$\{" + home_var + r"\}_http;", cluster_conf)
              is not None, "location / proxies to the home's HTTP upstream")
        check(re.search(r"proxy_next_upstream\s+error\s+timeout;", cluster_conf) is not None,
              "connection failures pass a request to the next replica (proxy_next_upstream error timeout)")


def run(check, read, flag_values, default_value, compose_text, image_cmd, includes):
    blocks, replicas, prefixes, cluster_ports, nginx_cluster = check_compose(
        check, flag_values, default_value, compose_text, image_cmd)
    cluster_conf = read("docker/nginx-cluster.conf")
    check_routing(check, cluster_conf, replicas, prefixes, image_cmd)
    cluster_listen = re.findall(r"^\s*listen\s+(\d+)\s*;", cluster_conf, re.M)
    check(cluster_ports and cluster_listen == [cluster_ports[0][1]],
          f"nginx-cluster.conf listens on {cluster_listen} = the cluster's published container port")

    # The cluster's nginx: the same edge limits, included and mounted as for the single server.
    cluster_includes = re.findall(r"^([ \t]*)include\s+tensepose/([\w.-]+)\s*;", cluster_conf, re.M)
    check(sorted(cluster_includes) == sorted(includes),
          f"nginx-cluster.conf includes the edge limits as nginx.conf does ({cluster_includes})")
    for _, name in cluster_includes:
        check(nginx_cluster is not None and
              f"./{name}:/etc/nginx/tensepose/{name}" in blocks.get(nginx_cluster, ""),
              f"compose mounts docker/{name} at /etc/nginx/tensepose/{name} for {nginx_cluster}")
