# app: the `tensepose-server`. tensepose_service holds everything testable without sockets
# (sessions, workers, persistence, samples, metrics); tensepose_transport adds HTTP
# (cpp-httplib) and WebSocket (Boost.Beast, kept to ws_listener.cpp and ws_session.cpp).
find_package(PkgConfig REQUIRED)
# cpp-httplib 0.11.4 is a compiled library: its pkg-config defines must be used exactly, or
# httplib::Request has another layout than in the library.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(SQLite3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED)
# libpq (libpq-dev) for the PostgreSQL session store; without it the server builds with SQLite
# only and --store is refused.
find_package(PostgreSQL)

add_library(tensepose_service STATIC
  src/ids.cpp
  src/log.cpp
  src/metrics.cpp
  src/origin_check.cpp
  src/pose_history.cpp
  src/process_stats.cpp
  src/samples.cpp
  src/service.cpp
  src/service_leases.cpp
  src/service_persistence.cpp
  src/service_restore.cpp
  src/frame_scheduler.cpp
  src/listener_set.cpp
  src/posing_model.cpp
  src/session.cpp
  src/sqlite_store.cpp
  src/stream_tickets.cpp
  src/token_hash.cpp
  src/thread_priority.cpp
  src/work_gate.cpp
  src/worker_pool.cpp)
target_include_directories(tensepose_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tensepose_service
  PUBLIC tensepose::bridge tensepose::protocol tensepose::core Threads::Threads
  PRIVATE SQLite::SQLite3 OpenSSL::Crypto)
if(PostgreSQL_FOUND)
  target_sources(tensepose_service PRIVATE src/postgres_store.cpp)
  target_link_libraries(tensepose_service PRIVATE PostgreSQL::PostgreSQL)
  target_compile_definitions(tensepose_service PUBLIC TENSEPOSE_HAVE_POSTGRES=1)
endif()
tensepose_warnings(tensepose_service)
tensepose_conversion_warnings(tensepose_service)

# The transports, as a library so that the latency benchmark can run them in-process.
add_library(tensepose_transport STATIC
  src/body_limits.cpp
  src/connection_cap.cpp
  src/creation_rate.cpp
  src/health_routes.cpp
  src/http_routes.cpp
  src/session_routes.cpp
  src/server_options.cpp
  src/ws_listener.cpp
  src/ws_session.cpp)
target_link_libraries(tensepose_transport PUBLIC tensepose_service PkgConfig::HTTPLIB Boost::headers
  PRIVATE ZLIB::ZLIB)
target_compile_definitions(tensepose_transport PRIVATE
  TENSEPOSE_VERSION="${PROJECT_VERSION}"
  TENSEPOSE_DEFAULT_WEB_DIR="${PROJECT_SOURCE_DIR}/web_client")
tensepose_warnings(tensepose_transport)
tensepose_conversion_warnings(tensepose_transport)

add_executable(tensepose-server src/main.cpp)
target_link_libraries(tensepose-server PRIVATE tensepose_transport)
tensepose_warnings(tensepose-server)
tensepose_conversion_warnings(tensepose-server)

# Edit-to-frame latency on loopback (bench/server_latency.cpp; not a Google Benchmark: it
# measures whole round trips through the real transports).
if(TENSEPOSE_BENCHMARKS)
  add_executable(server_latency_bench ${PROJECT_SOURCE_DIR}/bench/server_latency.cpp)
  target_link_libraries(server_latency_bench PRIVATE tensepose_transport)
  target_compile_definitions(server_latency_bench PRIVATE
    TENSEPOSE_SHARED_MESHES="${PROJECT_SOURCE_DIR}/../shared/meshes")
  tensepose_warnings(server_latency_bench)
endif()
