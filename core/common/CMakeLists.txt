# core/common: the few codecs core and protocol both need (base64, checked Draco attribute
# reads, the DRC mesh encoder), below both so that neither knows the other (README, "Layout and
# dependencies"). It depends on Draco alone: no core or protocol types, no JSON, no network.
file(GLOB TENSEPOSE_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tensepose_common STATIC ${TENSEPOSE_COMMON_SOURCES})
add_library(tensepose::common ALIAS tensepose_common)
target_include_directories(tensepose_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tensepose_common PUBLIC draco::draco)
tensepose_warnings(tensepose_common)
tensepose_conversion_warnings(tensepose_common)
