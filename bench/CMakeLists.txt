file(GLOB SAWOPT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${SAWOPT_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sawopt)
endforeach()

# bench_pareto compares with pagmo2's NSGA-II when pagmo is installed (Debian: libpagmo-dev).
find_package(Pagmo QUIET)
if(Pagmo_FOUND)
  target_link_libraries(bench_pareto PRIVATE Pagmo::pagmo)
  target_compile_definitions(bench_pareto PRIVATE SAWOPT_HAVE_PAGMO)
endif()
