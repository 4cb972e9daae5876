# Benchmarks: one Google Benchmark executable per bench/*_bench.cpp (built with
# TENSEPOSE_BENCHMARKS=ON). Meshes from ../shared/meshes are used when present.
find_package(benchmark REQUIRED)
set(TENSEPOSE_BENCH_MESHES "${PROJECT_SOURCE_DIR}/../shared/meshes" CACHE PATH
    "Folder of the shared meshes used by the benchmarks")
file(GLOB TENSEPOSE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${TENSEPOSE_BENCH_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE tensepose::core benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE
    TENSEPOSE_SHARED_MESHES="${TENSEPOSE_BENCH_MESHES}")
  tensepose_warnings(${name})
endforeach()
# frame_symbols_bench times a part of the frame encoder that is not public.
target_link_libraries(frame_symbols_bench PRIVATE tensepose::protocol draco::draco)
target_include_directories(frame_symbols_bench PRIVATE ${PROJECT_SOURCE_DIR}/protocol/src)

# Not a Google Benchmark: histograms of the Newton work per drag step (newton_histogram.cpp).
add_executable(newton_histogram newton_histogram.cpp)
target_link_libraries(newton_histogram PRIVATE tensepose::core)
target_compile_definitions(newton_histogram PRIVATE
  TENSEPOSE_SHARED_MESHES="${TENSEPOSE_BENCH_MESHES}")
tensepose_warnings(newton_histogram)
