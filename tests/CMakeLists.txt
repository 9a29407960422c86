find_package(Catch2 2.13 REQUIRED)
include(Catch)

file(GLOB_RECURSE PPI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ppi_tests ${PPI_TEST_SOURCES})
target_link_libraries(ppi_tests PRIVATE ppi_lib Catch2::Catch2 ppi_warnings)
target_include_directories(ppi_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ppi_tests PRIVATE
  PPI_PROBLEMS_DIR="${PPI_SHARED_PROBLEMS_DIR}"
  PPI_EXE="$<TARGET_FILE:ppi>"
  PPI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(ppi_tests ppi)
# Tests tagged [slow] run in CI through a second ctest label, not in the quick default loop.
catch_discover_tests(ppi_tests TEST_SPEC "~[slow]" PROPERTIES LABELS quick)
catch_discover_tests(ppi_tests TEST_SPEC "[slow]" TEST_PREFIX "slow:" PROPERTIES LABELS slow)
