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

add_library(ppi_warnings INTERFACE)
target_compile_options(ppi_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${PPI_WERROR}>:-Werror>)
if(PPI_SANITIZE)
  target_compile_options(ppi_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(ppi_warnings INTERFACE -fsanitize=address,undefined)
endif()

# The library: every concept of the pipeline, one file pair each.
file(GLOB_RECURSE PPI_LIB_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/runtime/*.cpp ${PROJECT_SOURCE_DIR}/stdlib/*.cpp
     ${PROJECT_SOURCE_DIR}/inference/*.cpp ${PROJECT_SOURCE_DIR}/lang/*.cpp)
add_library(ppi_lib STATIC ${PPI_LIB_SOURCES})
add_library(ppi::ppi ALIAS ppi_lib)
include(cmake/clp.cmake)
set_target_properties(ppi_lib PROPERTIES OUTPUT_NAME ppi POSITION_INDEPENDENT_CODE ON)
target_include_directories(ppi_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(ppi_lib PUBLIC Eigen3::Eigen Boost::headers fmt::fmt nlohmann_json::nlohmann_json
                      PRIVATE ppi_warnings)
target_compile_definitions(ppi_lib PUBLIC PPI_VERSION="${PROJECT_VERSION}")

# The command-line tool.
file(GLOB PPI_APP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/app/*.cpp)
add_executable(ppi ${PPI_APP_SOURCES})
target_link_libraries(ppi PRIVATE ppi_lib CLI11::CLI11 ppi_warnings)

# Third-party problem files live beside the project, never inside it.
set(PPI_SHARED_PROBLEMS_DIR "${PROJECT_SOURCE_DIR}/../shared/problems" CACHE PATH
    "Directory holding the standard Cassandra problem files used by tests and benchmarks")

if(PPI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PPI_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  add_subdirectory(fuzz)
endif()
