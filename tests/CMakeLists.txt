find_package(GTest REQUIRED)
include(GoogleTest)

# Tests that read ../shared/meshes skip with a message when the folder is absent.
set(TENSEPOSE_SHARED_MESHES "${PROJECT_SOURCE_DIR}/../shared/meshes" CACHE PATH
    "Folder of the shared test meshes")

file(GLOB TENSEPOSE_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(core_tests ${TENSEPOSE_CORE_TESTS})
target_link_libraries(core_tests PRIVATE tensepose::core GTest::gtest_main)
target_compile_definitions(core_tests PRIVATE
  TENSEPOSE_SHARED_MESHES="${TENSEPOSE_SHARED_MESHES}"
  TENSEPOSE_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions")
tensepose_warnings(core_tests)
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)

file(GLOB TENSEPOSE_PROTOCOL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/protocol/*.cpp)
if(TENSEPOSE_PROTOCOL_TESTS)
  add_executable(protocol_tests ${TENSEPOSE_PROTOCOL_TESTS})
  target_link_libraries(protocol_tests PRIVATE tensepose::protocol tensepose::common draco::draco
                        GTest::gtest_main)
  # draco_symbols_test checks a part of the frame encoder that is not public.
  target_include_directories(protocol_tests PRIVATE ${PROJECT_SOURCE_DIR}/protocol/src)
  tensepose_warnings(protocol_tests)
  gtest_discover_tests(protocol_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS protocol)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()

# The command-line tool, run as a user would (files in, files and stderr out).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME cli.tensepose COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.py
         $<TARGET_FILE:tensepose>)
set_tests_properties(cli.tensepose PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME cli.joints_out COMMAND Python3::Interpreter
         ${CMAKE_CURRENT_SOURCE_DIR}/cli/joints_out_test.py $<TARGET_FILE:tensepose>)
set_tests_properties(cli.joints_out PROPERTIES LABELS cli TIMEOUT 120)
