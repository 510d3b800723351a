# The `phri` command-line program: one binary, one file per subcommand.
file(GLOB PHRI_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(phri ${PHRI_CLI_SOURCES})
target_link_libraries(phri PRIVATE phri_core phri_identification phri_tuning CLI11::CLI11
                      nlohmann_json::nlohmann_json yaml-cpp)
target_compile_options(phri PRIVATE ${PHRI_WARNINGS})
set_target_properties(phri PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
