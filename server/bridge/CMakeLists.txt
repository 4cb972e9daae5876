# bridge: protocol documents <-> core types, shared by the `tensepose` command-line tool and the
# server. The only place (besides server/app) that sees both core and protocol.
add_library(tensepose_bridge STATIC
  src/error_convert.cpp
  src/load_report_json.cpp
  src/painted_regions.cpp
  src/pose_convert.cpp
  src/skeleton_convert.cpp)
add_library(tensepose::bridge ALIAS tensepose_bridge)
target_include_directories(tensepose_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tensepose_bridge PUBLIC tensepose::core tensepose::protocol)
tensepose_warnings(tensepose_bridge)
tensepose_conversion_warnings(tensepose_bridge)
