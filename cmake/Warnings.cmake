# Project-wide warning flags. TENSEPOSE_WERROR turns them into errors (CI sets it).
option(TENSEPOSE_WERROR "Treat warnings as errors" OFF)

function(tensepose_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wpedantic)
  # GCC 12 reports -Wrestrict inside libstdc++'s std::string for code such as "j" + to_string(i)
  # (GCC bug 105329, a false positive at -O2); it says nothing about our code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  # Under -fsanitize=address GCC 12 reports -Wmaybe-uninitialized inside libstdc++'s std::regex
  # and std::function (instrumentation defeats its flow analysis; cpp-httplib's routes use regex).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND TENSEPOSE_SANITIZE)
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  if(TENSEPOSE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# -Wconversion (STYLE.md): implicit conversions that may change a value (narrowing, sign) are
# errors under TENSEPOSE_WERROR. Set on every library and program target (common, core io, core,
# protocol, bridge, the server and the command-line tool); the test targets do not set it.
function(tensepose_conversion_warnings target)
  target_compile_options(${target} PRIVATE -Wconversion)
endfunction()
