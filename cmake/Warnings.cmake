# Project-wide warning flags. TENSEPOSE_WERROR turns them into errors (CI sets it).
option(TENSEPOSE_WERROR "Treat warnings as errors" OFF)

function(tensepose_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wpedantic)
  if(TENSEPOSE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
