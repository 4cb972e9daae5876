# core: the STGM engine. It must not depend on protocol/, JSON, HTTP or WebSocket libraries.
# Two libraries, one above the other (core/src/README.md gives the folders):
#   tensepose_core_io  src/mesh/ and src/io/: the mesh type, its topology and load repairs, and
#                      the mesh file formats (OBJ, OFF, PLY, STL, DRC, GLB). Knows nothing of
#                      skeletons, weights or the solver.
#   tensepose_core     src/stgm/, src/weights/, src/deform/: the paper (Ootsubo et al. 2012),
#                      from weights to the solved pose, plus skeleton and rig files; links io.
#   tensepose_common   common/: what core's io and protocol/ share (base64, checked Draco reads,
#                      the DRC mesh encoder, the Result template of status.h); below both, it
#                      includes neither (common/README.md).
#                      Inside core/ because the top-level layout is fixed (ARCHITECTURE.md).
# Internal headers are included by their path below src/ ("io/glb_accessors.h").
add_subdirectory(common)
file(GLOB TENSEPOSE_CORE_IO_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/mesh/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.cpp)
add_library(tensepose_core_io STATIC ${TENSEPOSE_CORE_IO_SOURCES})
add_library(tensepose::core_io ALIAS tensepose_core_io)
target_include_directories(tensepose_core_io
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tensepose_core_io
  PUBLIC Eigen3::Eigen tensepose::common
  PRIVATE OpenMeshCore draco::draco)
tensepose_warnings(tensepose_core_io)
tensepose_conversion_warnings(tensepose_core_io)

file(GLOB TENSEPOSE_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/stgm/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/weights/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/deform/*.cpp)
add_library(tensepose_core STATIC ${TENSEPOSE_CORE_SOURCES})
add_library(tensepose::core ALIAS tensepose_core)
target_include_directories(tensepose_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tensepose_core
  PUBLIC tensepose_core_io Eigen3::Eigen
  PRIVATE Threads::Threads)
tensepose_warnings(tensepose_core)
tensepose_conversion_warnings(tensepose_core)
