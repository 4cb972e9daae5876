cmake_minimum_required(VERSION 3.25)
project(tensepose VERSION 0.1.0 LANGUAGES CXX)

# Tensepose: skeleton-based posing of triangle meshes with the Skeleton TGM
# (Ootsubo, Kobayashi, Yamamoto, CAD&A 2012). Layers, strictly one way:
#   server -> protocol, server -> core; core and protocol know nothing of each other.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Warnings)

option(TENSEPOSE_SANITIZE "Build with address + undefined behaviour sanitizers" OFF)
if(TENSEPOSE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
option(TENSEPOSE_TSAN "Build with thread sanitizer" OFF)
if(TENSEPOSE_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
option(TENSEPOSE_BENCHMARKS "Build the benchmark programs" ON)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(draco REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)

add_subdirectory(core)
add_subdirectory(protocol)
add_subdirectory(server)

enable_testing()
add_subdirectory(tests)
if(TENSEPOSE_BENCHMARKS)
  add_subdirectory(bench)
endif()
