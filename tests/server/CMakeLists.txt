# Server tests: the service and the bridge without sockets (server_service_tests), and the real
# tensepose-server binary started on free ports and driven over HTTP and WebSocket
# (server_integration_tests).
find_package(Boost 1.74 REQUIRED)

add_executable(server_service_tests bridge_test.cpp frame_bytes_test.cpp frame_scheduling_test.cpp
  origin_check_test.cpp service_restart_test.cpp service_test.cpp skin_frames_test.cpp stgm_history_test.cpp
  thread_priority_test.cpp)
target_link_libraries(server_service_tests PRIVATE tensepose_service GTest::gtest_main)
# Persistence and containment (issue 12); SQLite to age and inspect databases.
find_package(SQLite3 REQUIRED)
target_sources(server_service_tests PRIVATE store_test.cpp)
target_link_libraries(server_service_tests PRIVATE SQLite::SQLite3)
# The store interface against both backends (issue 16), PostgreSQL on a throwaway server.
find_package(PostgreSQL)
target_sources(server_service_tests PRIVATE store_backends_test.cpp free_port.cpp)
if(PostgreSQL_FOUND)
  target_sources(server_service_tests PRIVATE postgres_server.cpp)
  target_link_libraries(server_service_tests PRIVATE PostgreSQL::PostgreSQL)
endif()
# The browser-decoder check runs tests/server/browser_decoder_check.cjs with web_client's three.
target_compile_definitions(server_service_tests PRIVATE TENSEPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TENSEPOSE_SHARED_MESHES="${TENSEPOSE_SHARED_MESHES}")
tensepose_warnings(server_service_tests)
# The reference frames evaluate README 6.1 as the protocol library does: no fused multiply-add.
set_source_files_properties(frame_bytes_test.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
gtest_discover_tests(server_service_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS server)
# The same byte-for-byte frame tests on the encoder's path for CPUs without AVX2.
add_test(NAME FrameBytesWithoutAvx2
  COMMAND server_service_tests --gtest_filter=FrameBytes.*:SkinFrames.*)
set_tests_properties(FrameBytesWithoutAvx2 PROPERTIES LABELS server
  ENVIRONMENT TENSEPOSE_FRAME_SIMD=sse2)

find_package(ZLIB REQUIRED)
add_executable(server_integration_tests integration_test.cpp streaming_test.cpp server_process.cpp
  free_port.cpp durability_test.cpp liveness_test.cpp overload_test.cpp region_brush_test.cpp
  transport_limits_test.cpp upload_test.cpp ws_client.cpp)
target_link_libraries(server_integration_tests PRIVATE
  tensepose::protocol PkgConfig::HTTPLIB Boost::headers Threads::Threads ZLIB::ZLIB SQLite::SQLite3
  GTest::gtest_main)
target_compile_definitions(server_integration_tests PRIVATE
  TENSEPOSE_SERVER_BINARY="$<TARGET_FILE:tensepose-server>")
add_dependencies(server_integration_tests tensepose-server)
# Replicas on one PostgreSQL (issue 16).
if(PostgreSQL_FOUND)
  target_sources(server_integration_tests PRIVATE replicas_test.cpp postgres_server.cpp)
  target_link_libraries(server_integration_tests PRIVATE PostgreSQL::PostgreSQL)
endif()
tensepose_warnings(server_integration_tests)
gtest_discover_tests(server_integration_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "server;integration" TIMEOUT 300)
