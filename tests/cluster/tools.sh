# Sourced by the scripts of tests/cluster (with $root, the repository): the programs the local
# cluster runs, from the environment or their Debian places, and two helpers.
#   TENSEPOSE_SERVER  the server binary (default build/ci/bin/tensepose-server)
#   PG_BIN            PostgreSQL's programs (default /usr/lib/postgresql/15/bin)
#   NGINX             the nginx binary (default /usr/sbin/nginx, else nginx on PATH)
server="${TENSEPOSE_SERVER:-$root/build/ci/bin/tensepose-server}"
pg_bin="${PG_BIN:-/usr/lib/postgresql/15/bin}"
nginx="${NGINX:-/usr/sbin/nginx}"
[ -x "$nginx" ] || nginx="$(command -v nginx || true)"

# N free loopback ports on one line (another process may take one meanwhile: rare, loud).
free_ports() {
  python3 -c '
import socket, sys
socks = [socket.socket() for _ in range(int(sys.argv[1]))]
for s in socks: s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in socks))' "$1"
}

# Whether /api/v1/health answers ok on loopback PORT (the image's HEALTHCHECK script).
healthy() {
  TENSEPOSE_PORT="$1" "$root/docker/healthcheck.sh" >/dev/null 2>&1
}
