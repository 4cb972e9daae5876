# Tensepose with a reverse proxy: `docker compose -f docker/compose.yml up --build`, then open
# http://localhost:8080/. nginx (docker/nginx.conf) puts the server's two ports (HTTP 8080,
# WebSocket 8081) behind one; only nginx's port is published.
#   TENSEPOSE_PORT               host port of the proxy (default 8080)
#   TENSEPOSE_PUBLIC_STREAM_URL  base of the WebSocket URLs handed to clients, as the browser
#                                reaches the proxy (default ws://localhost:8080; set it when the
#                                host name or port differs, e.g. wss://tp.example.org)
#
# The cluster (profile "cluster"): `docker compose -f docker/compose.yml --profile cluster up
# --build nginx-cluster`, then open http://localhost:8090/. Three replicas (replica0..2) share
# one PostgreSQL (postgres, not published); nginx (docker/nginx-cluster.conf) routes each
# session by its id's first hex digit to the replica that created it (--id-prefix), the others
# as backups, and spreads new sessions round robin. README.md "Cluster" says how failover works.
#   TENSEPOSE_CLUSTER_PORT               host port of the cluster's proxy (default 8090)
#   TENSEPOSE_CLUSTER_PUBLIC_STREAM_URL  as TENSEPOSE_PUBLIC_STREAM_URL, for the cluster's proxy
#                                        (default ws://localhost:8090)
#   TENSEPOSE_PG_PASSWORD                the database password (default tensepose: set your own)
#   TENSEPOSE_LEASE_SECONDS              a session's ownership lease (default 10)
name: tensepose

services:
  tensepose:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: tensepose-server:latest
    # The image's CMD plus --public-stream-url: POST /api/v1/sessions then returns
    # BASE/api/v1/sessions/ID/stream?token=T, i.e. the WebSocket through nginx.
    command:
      - --host
      - 0.0.0.0
      - --port
      - "8080"
      - --ws-port
      - "8081"
      - --data
      - /data
      - --web
      - /app/web_client
      - --public-stream-url
      - ${TENSEPOSE_PUBLIC_STREAM_URL:-ws://localhost:8080}
    volumes:
      - tensepose-data:/data
    expose:
      - "8080"
      - "8081"
    restart: unless-stopped
    stop_grace_period: 30s

  nginx:
    image: nginx:1.22
    depends_on:
      tensepose:
        condition: service_healthy
    volumes:
      - ./nginx.conf:/etc/nginx/conf.d/default.conf:ro
      - ./nginx-limits.conf:/etc/nginx/tensepose/nginx-limits.conf:ro
      - ./nginx-limits-server.conf:/etc/nginx/tensepose/nginx-limits-server.conf:ro
    ports:
      - "${TENSEPOSE_PORT:-8080}:8080"
    restart: unless-stopped

  postgres:
    profiles: [cluster]
    image: postgres:15
    environment:
      POSTGRES_USER: tensepose
      POSTGRES_DB: tensepose
      POSTGRES_PASSWORD: ${TENSEPOSE_PG_PASSWORD:-tensepose}
    volumes:
      - tensepose-pg:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "tensepose", "-d", "tensepose"]
      interval: 2s
      timeout: 2s
      retries: 30
    restart: unless-stopped

  # The three replicas differ only in --replica-id and --id-prefix (nginx-cluster.conf's map).
  # replica1 and replica2 start once replica0 is healthy, so one replica creates the schema.
  replica0:
    profiles: [cluster]
    image: tensepose-server:latest
    build:
      context: ..
      dockerfile: docker/Dockerfile
    command:
      - --host
      - 0.0.0.0
      - --port
      - "8080"
      - --ws-port
      - "8081"
      - --web
      - /app/web_client
      - --public-stream-url
      - ${TENSEPOSE_CLUSTER_PUBLIC_STREAM_URL:-ws://localhost:8090}
      - --store
      - postgresql://tensepose:${TENSEPOSE_PG_PASSWORD:-tensepose}@postgres:5432/tensepose
      - --lease-seconds
      - ${TENSEPOSE_LEASE_SECONDS:-10}
      - --replica-id
      - replica0
      - --id-prefix
      - "0"
    depends_on:
      postgres:
        condition: service_healthy
    expose:
      - "8080"
      - "8081"
    restart: unless-stopped
    stop_grace_period: 30s

  replica1:
    profiles: [cluster]
    image: tensepose-server:latest
    command:
      - --host
      - 0.0.0.0
      - --port
      - "8080"
      - --ws-port
      - "8081"
      - --web
      - /app/web_client
      - --public-stream-url
      - ${TENSEPOSE_CLUSTER_PUBLIC_STREAM_URL:-ws://localhost:8090}
      - --store
      - postgresql://tensepose:${TENSEPOSE_PG_PASSWORD:-tensepose}@postgres:5432/tensepose
      - --lease-seconds
      - ${TENSEPOSE_LEASE_SECONDS:-10}
      - --replica-id
      - replica1
      - --id-prefix
      - "1"
    depends_on:
      postgres:
        condition: service_healthy
      replica0:
        condition: service_healthy
    expose:
      - "8080"
      - "8081"
    restart: unless-stopped
    stop_grace_period: 30s

  replica2:
    profiles: [cluster]
    image: tensepose-server:latest
    command:
      - --host
      - 0.0.0.0
      - --port
      - "8080"
      - --ws-port
      - "8081"
      - --web
      - /app/web_client
      - --public-stream-url
      - ${TENSEPOSE_CLUSTER_PUBLIC_STREAM_URL:-ws://localhost:8090}
      - --store
      - postgresql://tensepose:${TENSEPOSE_PG_PASSWORD:-tensepose}@postgres:5432/tensepose
      - --lease-seconds
      - ${TENSEPOSE_LEASE_SECONDS:-10}
      - --replica-id
      - replica2
      - --id-prefix
      - "2"
    depends_on:
      postgres:
        condition: service_healthy
      replica0:
        condition: service_healthy
    expose:
      - "8080"
      - "8081"
    restart: unless-stopped
    stop_grace_period: 30s

  nginx-cluster:
    profiles: [cluster]
    image: nginx:1.22
    depends_on:
      replica0:
        condition: service_healthy
      replica1:
        condition: service_healthy
      replica2:
        condition: service_healthy
    volumes:
      - ./nginx-cluster.conf:/etc/nginx/conf.d/default.conf:ro
      - ./nginx-limits.conf:/etc/nginx/tensepose/nginx-limits.conf:ro
      - ./nginx-limits-server.conf:/etc/nginx/tensepose/nginx-limits-server.conf:ro
    ports:
      - "${TENSEPOSE_CLUSTER_PORT:-8090}:8080"
    restart: unless-stopped

volumes:
  tensepose-data:
  tensepose-pg:
