# server: transport -> service -> core, plus the command-line tool. Each part is a
# subdirectory with its own CMakeLists.txt:
#   bridge/  protocol documents <-> core types (shared by the CLI and the service)
#   cli/     the `tensepose` command-line tool
#   app/     the `tensepose-server` (service, HTTP, WebSocket, persistence)
foreach(part bridge cli app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
