# syntax=docker/dockerfile:1
# Tensepose server image. Build from the repository root:
#   docker build -f docker/Dockerfile -t tensepose-server .
# or `docker compose -f docker/compose.yml up --build` (see docker/README.md).
#
# Both stages install with .ci/install-deps.sh, the one install script the README command and
# CI (.ci/run) use, and the binary is built with the same CMake release preset as .ci/serve.sh.
# tests/docker/check_static.py checks that every path named here exists in the repository.

# ---- build: Debian 12 with the full tool chain ----------------------------------------------
FROM debian:12 AS build
WORKDIR /src
# The install script first (with the web client's lock file, for `npm ci`), so the dependency
# layer is reused while only sources change.
COPY .ci/install-deps.sh .ci/install-deps.sh
COPY web_client/package.json web_client/package-lock.json web_client/
RUN .ci/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY CMakeLists.txt CMakePresets.json ./
COPY cmake cmake
COPY core core
COPY protocol protocol
COPY server server
COPY tests tests
COPY bench bench
RUN cmake --preset release \
 && cmake --build --preset release -j "$(nproc)" --target tensepose-server tensepose
COPY web_client web_client

# ---- runtime: slim Debian 12, runtime libraries only ---------------------------------------
FROM debian:12-slim AS runtime
COPY .ci/install-deps.sh /tmp/install-deps.sh
RUN /tmp/install-deps.sh --runtime && rm -rf /var/lib/apt/lists/* /tmp/install-deps.sh
RUN groupadd --system tensepose \
 && useradd --system --gid tensepose --home-dir /app --no-create-home --shell /usr/sbin/nologin tensepose \
 && mkdir -p /data /app/web_client/node_modules/three/examples \
 && chown tensepose:tensepose /data
COPY --from=build /src/build/release/bin/tensepose-server /src/build/release/bin/tensepose /usr/local/bin/
# The UI: its own files, and of three.js only what index.html's import map and the Draco
# decoder path of js/main.js load (build/ and examples/jsm/), not the dev dependencies.
COPY --from=build /src/web_client/index.html /src/web_client/style.css /app/web_client/
COPY --from=build /src/web_client/js /app/web_client/js
COPY --from=build /src/web_client/node_modules/three/package.json /src/web_client/node_modules/three/LICENSE /app/web_client/node_modules/three/
COPY --from=build /src/web_client/node_modules/three/build /app/web_client/node_modules/three/build
COPY --from=build /src/web_client/node_modules/three/examples/jsm /app/web_client/node_modules/three/examples/jsm
COPY docker/healthcheck.sh /usr/local/bin/tensepose-healthcheck

USER tensepose
WORKDIR /app
VOLUME ["/data"]
# HTTP (JSON API under /api/v1 and the UI at /) and the WebSocket (--ws-port).
EXPOSE 8080 8081
ENV TENSEPOSE_PORT=8080
# bash's /dev/tcp, no extra package: GET /api/v1/health must answer 200 {"status":"ok"}.
HEALTHCHECK --interval=30s --timeout=10s --start-period=20s --retries=3 \
  CMD ["tensepose-healthcheck"]
ENTRYPOINT ["tensepose-server"]
CMD ["--host", "0.0.0.0", "--port", "8080", "--ws-port", "8081", "--data", "/data", "--web", "/app/web_client"]
