# The `sawopt` command: a thin layer over the library (one file per subcommand).
file(GLOB SAWOPT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(sawopt_cli ${SAWOPT_CLI_SOURCES})
set_target_properties(sawopt_cli PROPERTIES OUTPUT_NAME sawopt RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(sawopt_cli PRIVATE sawopt CLI11::CLI11)
# src/ for physics/check.hpp (detail::quoted, the one quoting of names in messages).
target_include_directories(sawopt_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(sawopt_cli PRIVATE -Wall -Wextra)
target_compile_definitions(sawopt_cli PRIVATE SAWOPT_VERSION="${PROJECT_VERSION}")
