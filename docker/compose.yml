# Tensepose with a reverse proxy: `docker compose -f docker/compose.yml up --build`, then open
# http://localhost:8080/. nginx (docker/nginx.conf) puts the server's two ports (HTTP 8080,
# WebSocket 8081) behind one; only nginx's port is published.
#   TENSEPOSE_PORT               host port of the proxy (default 8080)
#   TENSEPOSE_PUBLIC_STREAM_URL  base of the WebSocket URLs handed to clients, as the browser
#                                reaches the proxy (default ws://localhost:8080; set it when the
#                                host name or port differs, e.g. wss://tp.example.org)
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

volumes:
  tensepose-data:
