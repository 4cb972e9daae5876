# core: the STGM engine. Mesh, skeleton, STGM build + solve, weights, parametrization, blend and
# mesh file formats. It must not depend on protocol/, JSON, HTTP or WebSocket libraries.
file(GLOB TENSEPOSE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tensepose_core STATIC ${TENSEPOSE_CORE_SOURCES})
add_library(tensepose::core ALIAS tensepose_core)
target_include_directories(tensepose_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tensepose_core
  PUBLIC Eigen3::Eigen
  PRIVATE OpenMeshCore draco::draco Threads::Threads)
tensepose_warnings(tensepose_core)
