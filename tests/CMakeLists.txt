find_package(Catch2 2.13 REQUIRED)
include(Catch)

file(GLOB_RECURSE PPI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ppi_tests ${PPI_TEST_SOURCES})
find_package(PNG REQUIRED)  # decodes the report's pictures (tests/report/gnuplot_test.cpp)
target_link_libraries(ppi_tests PRIVATE ppi_lib Catch2::Catch2 PNG::PNG ppi_warnings)
# The command line's own pieces that are tested as units (the rest through the executable).
target_sources(ppi_tests PRIVATE ${PROJECT_SOURCE_DIR}/app/progress.cpp)
target_include_directories(ppi_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ppi_tests PRIVATE
  PPI_PROBLEMS_DIR="${PPI_SHARED_PROBLEMS_DIR}"
  PPI_EXE="$<TARGET_FILE:ppi>"
  PPI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The multi-rank tests run `mpirun -n K ppi ...` when this build has Open MPI (not under the
# sanitizers: Open MPI's own allocations at MPI_Init read as leaks).
if(PPI_HAVE_MPI AND NOT PPI_SANITIZE)
  target_compile_definitions(ppi_tests PRIVATE PPI_MPIRUN="${MPIEXEC_EXECUTABLE}")
endif()
add_dependencies(ppi_tests ppi)
# Tests tagged [slow] run in CI through a second ctest label, not in the quick default loop.
catch_discover_tests(ppi_tests TEST_SPEC "~[slow]" PROPERTIES LABELS quick)
catch_discover_tests(ppi_tests TEST_SPEC "[slow]" TEST_PREFIX "slow:" PROPERTIES LABELS slow)

# The docs' shell blocks, run as written (tools/doc_test.sh; the conventions are in
# docs/contributing.md): one test per Markdown file, every block in a fresh directory laid out like
# a checkout whose build/ is this build (time limits ×5 under the sanitizers). The check of the
# runner itself runs its fixture.
file(GLOB PPI_DOC_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/*.md)
foreach(doc IN LISTS PPI_DOC_FILES)
  file(RELATIVE_PATH doc_name ${PROJECT_SOURCE_DIR} ${doc})
  add_test(NAME doc:${doc_name} COMMAND bash ${PROJECT_SOURCE_DIR}/tools/doc_test.sh --build $<TARGET_FILE_DIR:ppi>
                                        --time-factor $<IF:$<BOOL:${PPI_SANITIZE}>,5,1> ${doc})
  set_tests_properties(doc:${doc_name} PROPERTIES LABELS "quick;docs" TIMEOUT 3600)
endforeach()
add_test(NAME doc_test.self_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/doc_test_check.sh $<TARGET_FILE_DIR:ppi>)
set_tests_properties(doc_test.self_check PROPERTIES LABELS "quick;docs")
