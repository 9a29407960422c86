# Benchmarks report speed as ratios against a baseline measured in the same run.
file(GLOB PPI_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${PPI_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ppi_lib CLI11::CLI11 ppi_warnings)
  target_compile_definitions(${name} PRIVATE PPI_PROBLEMS_DIR="${PPI_SHARED_PROBLEMS_DIR}")
endforeach()
