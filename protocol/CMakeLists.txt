# protocol: the wire contract. Value types, JSON codecs with the path of a bad field, the
# frame header and Draco frame codec. It must not depend on core/ or on a transport library;
# what it shares with core (base64, checked Draco reads, the DRC encoder, the Result template
# of error.h) is in core/common/ (tensepose_common, the one part of core/ it may use).
file(GLOB TENSEPOSE_PROTOCOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tensepose_protocol STATIC ${TENSEPOSE_PROTOCOL_SOURCES})
add_library(tensepose::protocol ALIAS tensepose_protocol)
target_include_directories(tensepose_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tensepose_protocol
  PUBLIC nlohmann_json::nlohmann_json tensepose::common
  PRIVATE draco::draco)
tensepose_warnings(tensepose_protocol)
tensepose_conversion_warnings(tensepose_protocol)
# The frame predictor rounds rotation matrices from float64 quaternions; a decoder in another
# language (the page, the load tool) must get the same integers, so no fused multiply-add.
target_compile_options(tensepose_protocol PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
