cmake_minimum_required(VERSION 3.25)
project(ppi VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Nonparametric Bayesian policy priors for reinforcement learning in POMDPs")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PPI_WERROR "Treat compiler warnings as errors" OFF)
option(PPI_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PPI_BUILD_TESTS "Build the Catch2 test suite" ON)
option(PPI_BUILD_BENCH "Build the benchmarks in bench/" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(box2d REQUIRED)  # the snake's physics (stdlib/simulators/snake_body.cpp)

# ppi's own targets only (never exported): warnings. GCC 12 at -O3 reports some assignments of a
# string literal to a std::string as an overlapping memcpy (-Wrestrict inside libstdc++, a false
# positive that comes and goes with inlining); it is off for GCC < 13.
add_library(ppi_warnings INTERFACE)
target_compile_options(ppi_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${PPI_WERROR}>:-Werror>
                       $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)

# The library: every concept of the pipeline, one file pair each.
file(GLOB_RECURSE PPI_LIB_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/runtime/*.cpp ${PROJECT_SOURCE_DIR}/stdlib/*.cpp ${PROJECT_SOURCE_DIR}/engine/*.cpp
     ${PROJECT_SOURCE_DIR}/inference/*.cpp ${PROJECT_SOURCE_DIR}/lang/*.cpp ${PROJECT_SOURCE_DIR}/report/*.cpp)
include(GNUInstallDirs)

# ppi::headers: the public headers and what they include, without libppi. Plugins link this
# only: their calls into ppi resolve to the ppi executable that loads them (engine/plugin.hpp).
add_library(ppi_headers INTERFACE)
add_library(ppi::headers ALIAS ppi_headers)
set_target_properties(ppi_headers PROPERTIES EXPORT_NAME headers)
target_include_directories(ppi_headers INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/ppi>)
target_link_libraries(ppi_headers INTERFACE Eigen3::Eigen Boost::headers fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(ppi_headers INTERFACE PPI_VERSION="${PROJECT_VERSION}")
target_compile_features(ppi_headers INTERFACE cxx_std_20)
# The ABI of ppi's types. It sits on ppi::headers, so libppi, the ppi executable, the tests, plugins
# and programs linking ppi::ppi (in this tree or through find_package(ppi)) all compile with it.
#  * Eigen's heap allocator and alignment. ppi's types hold Eigen matrices that one side allocates
#    and the other frees, inline (~Pomdp in a user's main()). Eigen chooses, per translation unit,
#    between plain malloc/free and its "handmade" aligned allocator (malloc + an offset, the
#    original pointer stored before the data), and how aligned it assumes heap data to be, from
#    the vector ISA (-mavx: 32 bytes) and from -fsanitize=address. A program built with other
#    flags than libppi then frees pointers it did not allocate (under ASan "attempting free on
#    address which was not malloc()-ed" in ~Pomdp; with -mavx2, free(0x21) and a segfault).
#    Pinned here, the choice no longer depends on the flags: 16-byte alignment, handmade allocator.
#  * The sanitizers (PPI_SANITIZE): a sanitized libppi needs its consumers compiled (Eigen's
#    choice above, the instrumentation) and linked (the runtimes) with the same -fsanitize.
target_compile_definitions(ppi_headers INTERFACE EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=0)
if(PPI_SANITIZE)
  target_compile_options(ppi_headers INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(ppi_headers INTERFACE -fsanitize=address,undefined)
endif()

add_library(ppi_lib STATIC ${PPI_LIB_SOURCES})
add_library(ppi::ppi ALIAS ppi_lib)
include(cmake/clp.cmake)
include(cmake/mpi.cmake)
set_target_properties(ppi_lib PROPERTIES OUTPUT_NAME ppi EXPORT_NAME ppi POSITION_INDEPENDENT_CODE ON)
target_link_libraries(ppi_lib PUBLIC ppi_headers box2d::box2d ${CMAKE_DL_LIBS} PRIVATE $<BUILD_INTERFACE:ppi_warnings>)
include(cmake/snake_expert.cmake)

# The command-line tool. It holds the whole library and exports its symbols, so that plugins
# loaded with --plugin find every ppi function they call.
file(GLOB PPI_APP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/app/*.cpp)
add_executable(ppi ${PPI_APP_SOURCES})
add_executable(ppi::cli ALIAS ppi)
target_link_libraries(ppi PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,ppi_lib>" CLI11::CLI11 ppi_warnings)
set_target_properties(ppi PROPERTIES ENABLE_EXPORTS ON EXPORT_NAME cli)

# Third-party problem files live beside the project, never inside it.
set(PPI_SHARED_PROBLEMS_DIR "${PROJECT_SOURCE_DIR}/../shared/problems" CACHE PATH
    "Directory holding the standard Cassandra problem files used by tests and benchmarks")

if(PPI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # The user-kernel example, built as a plugin and as its own executable, with its own tests;
  # ppi_tests also compiles its kernel in and loads the plugin through the CLI.
  add_subdirectory(examples/custom_kernel)
  target_sources(ppi_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples/custom_kernel/sticky_dirichlet.cpp)
  target_compile_definitions(ppi_tests PRIVATE PPI_CUSTOM_KERNEL_PLUGIN="$<TARGET_FILE:sticky_dirichlet>")
  add_dependencies(ppi_tests sticky_dirichlet)
  # The user-planner example: a plugin whose planner runs in `ppi solve` and `ppi infer`.
  add_subdirectory(examples/custom_planner)
  target_compile_definitions(ppi_tests PRIVATE PPI_CUSTOM_PLANNER_PLUGIN="$<TARGET_FILE:blind_planner>")
  add_dependencies(ppi_tests blind_planner)
  # The user-simulator example: a world given as a generative model, in a plugin; ppi_tests also
  # compiles it in and runs the protocol on it.
  add_subdirectory(examples/custom_simulator)
  target_sources(ppi_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples/custom_simulator/drift.cpp)
  target_compile_definitions(ppi_tests PRIVATE PPI_CUSTOM_SIMULATOR_PLUGIN="$<TARGET_FILE:drift_world>")
  add_dependencies(ppi_tests drift_world)
endif()

# `cmake --install build --prefix DIR`, then find_package(ppi) with CMAKE_PREFIX_PATH=DIR:
# ppi::ppi (the library), ppi::headers (for plugins), ppi::cli (the ppi executable).
include(CMakePackageConfigHelpers)
set(PPI_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ppi)
install(TARGETS ppi_lib ppi_headers ppi EXPORT ppiTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY runtime lang stdlib inference engine report DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ppi
        FILES_MATCHING PATTERN "*.hpp")
install(EXPORT ppiTargets NAMESPACE ppi:: DESTINATION ${PPI_CMAKE_DIR})
configure_package_config_file(cmake/ppiConfig.cmake.in ${PROJECT_BINARY_DIR}/ppiConfig.cmake
                              INSTALL_DESTINATION ${PPI_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ppiConfigVersion.cmake VERSION ${PROJECT_VERSION}
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ppiConfig.cmake ${PROJECT_BINARY_DIR}/ppiConfigVersion.cmake
        DESTINATION ${PPI_CMAKE_DIR})
if(PPI_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  add_subdirectory(fuzz)
endif()
