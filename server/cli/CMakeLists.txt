# The `tensepose` command-line tool: deform, weights, info.
add_executable(tensepose main.cpp command_line.cpp rigged_mesh.cpp deform_command.cpp
  info_command.cpp rig_command.cpp weights_command.cpp)
target_link_libraries(tensepose PRIVATE tensepose::bridge)
tensepose_warnings(tensepose)
tensepose_conversion_warnings(tensepose)
