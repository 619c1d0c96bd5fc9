find_package(doctest REQUIRED)
include(doctest)

# One doctest binary; each test file covers one header (STYLE 2). Independent reference
# formulations used only by the tests live in tests/reference/.
file(GLOB SAWOPT_TEST_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/reference/*.cpp)
add_executable(sawopt_tests ${SAWOPT_TEST_SOURCES})
target_link_libraries(sawopt_tests PRIVATE sawopt doctest::doctest)
target_include_directories(sawopt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sawopt_tests PRIVATE
  SAWOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SAWOPT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  SAWOPT_CLI="$<TARGET_FILE:sawopt_cli>")
add_dependencies(sawopt_tests sawopt_cli)
doctest_discover_tests(sawopt_tests)
