# The `tensepose` command-line tool: deform, weights, info.
add_executable(tensepose main.cpp commands.cpp)
target_link_libraries(tensepose PRIVATE tensepose::bridge)
tensepose_warnings(tensepose)
