# The libFuzzer target of the .ppl parser. Added by the top-level CMakeLists.txt only when the
# C++ compiler is clang (libFuzzer ships with clang); fuzz/run.sh configures such a build in
# build-fuzz/. It compiles the front end's sources directly rather than linking ppi_lib, so a
# fuzzing build needs nothing but Boost headers and fmt.
# The parser and what it needs; the checker and lowering (lang/check*, lang/lower*) need the
# whole runtime and are not part of the fuzzed surface.
set(PPI_FUZZ_SOURCES ast ast_printer diagnostics parser source)
list(TRANSFORM PPI_FUZZ_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/lang/)
list(TRANSFORM PPI_FUZZ_SOURCES APPEND .cpp)
add_executable(ppi_parser_fuzzer parser_fuzzer.cpp ${PPI_FUZZ_SOURCES}
               ${PROJECT_SOURCE_DIR}/runtime/diagnostic.cpp ${PROJECT_SOURCE_DIR}/runtime/text.cpp)
target_include_directories(ppi_parser_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ppi_parser_fuzzer PRIVATE Boost::headers fmt::fmt ppi_warnings)
target_compile_options(ppi_parser_fuzzer PRIVATE -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer)
target_link_options(ppi_parser_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)

# The readers of the files users hand to ppi: .POMDP (Cassandra), histories (JSON Lines) and
# controllers (FSC JSON). They live in runtime/ and stdlib/, which need nothing above them (the
# layering rule), so those two folders are compiled once here, instrumented for the fuzzers. The
# built-in simulators (stdlib/simulators/: the snake's physics, RRT and clustering) read no file
# and are left out, and with them Box2D, OMPL and dlib.
file(GLOB_RECURSE PPI_FUZZ_BASE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/runtime/*.cpp ${PROJECT_SOURCE_DIR}/stdlib/*.cpp)
list(FILTER PPI_FUZZ_BASE_SOURCES EXCLUDE REGEX "/stdlib/simulators/")
add_library(ppi_fuzz_base STATIC ${PPI_FUZZ_BASE_SOURCES})
target_link_libraries(ppi_fuzz_base PUBLIC ppi_headers PRIVATE ppi_warnings)
target_compile_options(ppi_fuzz_base PUBLIC -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer)
foreach(target cassandra history fsc)
  add_executable(ppi_${target}_fuzzer ${target}_fuzzer.cpp)
  target_link_libraries(ppi_${target}_fuzzer PRIVATE ppi_fuzz_base ppi_warnings)
  target_compile_options(ppi_${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(ppi_${target}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
