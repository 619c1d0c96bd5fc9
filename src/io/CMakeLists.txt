# Every JSON document sawopt reads or writes (problems, postures, evaluations, fronts,
# maps) and the atomic file writer. On physics and optimize (for the result types).
file(GLOB SAWOPT_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sawopt_io ${SAWOPT_IO_SOURCES})
add_library(sawopt::io ALIAS sawopt_io)
target_include_directories(sawopt_io PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(sawopt_io PUBLIC sawopt_optimize nlohmann_json::nlohmann_json)
# URDF arms (urdf_arm.cpp): urdfdom, the parser ROS uses. Its CMake config exports the
# imported target urdfdom::urdfdom_model (which brings urdfdom_headers and console_bridge).
find_package(urdfdom REQUIRED CONFIG)
target_link_libraries(sawopt_io PRIVATE urdfdom::urdfdom_model)
target_compile_options(sawopt_io PRIVATE ${SAWOPT_WARNINGS})
set_target_properties(sawopt_io PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME io)
