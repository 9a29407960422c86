# A planner and an expert of one's own for ppi, built as a plugin (MODULE library) for
#   ppi solve --plugin libblind_planner.so --planner blind PROBLEM
#   ppi infer --plugin libblind_planner.so blind.ppl      (the planner: agent and expert)
#   ppi infer --plugin libblind_planner.so repeat.ppl     (the expert)
# It links only ppi's headers: its calls into ppi resolve to the ppi executable that loads it.
# Standalone, against an installed ppi:
#   cmake -S examples/custom_planner -B build-blind -G Ninja -DCMAKE_PREFIX_PATH=/where/ppi/is/installed
#   cmake --build build-blind && ctest --test-dir build-blind
cmake_minimum_required(VERSION 3.25)
project(ppi_custom_planner LANGUAGES CXX)

if(NOT TARGET ppi::ppi)
  find_package(ppi 0.1 REQUIRED)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  enable_testing()
endif()

add_library(blind_planner MODULE blind_planner.cpp plugin.cpp)
target_link_libraries(blind_planner PRIVATE ppi::headers)
set_target_properties(blind_planner PROPERTIES PREFIX "lib")

if(TARGET ppi::cli)
  set(PPI_COMMAND $<TARGET_FILE:ppi::cli>)
  # The plugin's planner solves a problem on its own and plans every sampled model of a run.
  add_test(NAME custom_planner.plugin_solve
           COMMAND ${PPI_COMMAND} solve --plugin $<TARGET_FILE:blind_planner> --planner blind builtin:tiger --episodes 100)
  set_tests_properties(custom_planner.plugin_solve PROPERTIES PASS_REGULAR_EXPRESSION "planner +blind")
  add_test(NAME custom_planner.plugin_infer
           COMMAND ${PPI_COMMAND} infer --plugin $<TARGET_FILE:blind_planner> ${CMAKE_CURRENT_SOURCE_DIR}/blind.ppl
                   --out ${CMAKE_CURRENT_BINARY_DIR}/blind-plugin-run --force -q)
  # The plugin's expert gives the demonstrations of a run.
  add_test(NAME custom_planner.plugin_expert
           COMMAND ${PPI_COMMAND} infer --plugin $<TARGET_FILE:blind_planner> ${CMAKE_CURRENT_SOURCE_DIR}/repeat.ppl
                   --out ${CMAKE_CURRENT_BINARY_DIR}/repeat-plugin-run --force -q)
endif()
get_property(custom_planner_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${custom_planner_tests} PROPERTIES LABELS quick)
