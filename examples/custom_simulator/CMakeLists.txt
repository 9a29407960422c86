# A world of one's own for ppi, given as a simulator and built as a plugin (MODULE library) for
#   ppi infer --plugin libdrift_world.so drift.ppl
# It links only ppi's headers: its calls into ppi resolve to the ppi executable that loads it.
# Standalone, against an installed ppi:
#   cmake -S examples/custom_simulator -B build-drift -G Ninja -DCMAKE_PREFIX_PATH=/where/ppi/is/installed
#   cmake --build build-drift && ctest --test-dir build-drift
cmake_minimum_required(VERSION 3.25)
project(ppi_custom_simulator LANGUAGES CXX)

if(NOT TARGET ppi::ppi)
  find_package(ppi 0.1 REQUIRED)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  enable_testing()
endif()

add_library(drift_world MODULE drift.cpp plugin.cpp)
target_link_libraries(drift_world PRIVATE ppi::headers)
set_target_properties(drift_world PROPERTIES PREFIX "lib")

if(TARGET ppi::cli)
  set(PPI_COMMAND $<TARGET_FILE:ppi::cli>)
  # The iPOMDP learns the simulated world from its own episodes and the expert's controller; the
  # table has no true-model column (the world has no tabular model) and has the expert's.
  add_test(NAME custom_simulator.plugin_infer
           COMMAND ${PPI_COMMAND} infer --plugin $<TARGET_FILE:drift_world> ${CMAKE_CURRENT_SOURCE_DIR}/drift.ppl
                   --out ${CMAKE_CURRENT_BINARY_DIR}/drift-plugin-run --force)
  set_tests_properties(custom_simulator.plugin_infer PROPERTIES PASS_REGULAR_EXPRESSION "\\| random \\| expert \\|"
                                                                FAIL_REGULAR_EXPRESSION "\\| true model \\|")
endif()
get_property(custom_simulator_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${custom_simulator_tests} PROPERTIES LABELS quick)
