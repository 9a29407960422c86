# COIN-OR Clp (Debian: coinor-libclp-dev), the LP backend of inference/planning/lp_solver.cpp.
# Included by the top-level CMakeLists.txt right after ppi_lib is declared.
find_path(PPI_CLP_INCLUDE_DIR ClpSimplex.hpp PATH_SUFFIXES coin coin-or
          DOC "directory holding ClpSimplex.hpp (coinor-libclp-dev)")
find_library(PPI_CLP_LIBRARY Clp DOC "COIN-OR Clp")
find_library(PPI_COINUTILS_LIBRARY CoinUtils DOC "COIN-OR CoinUtils")
if(NOT PPI_CLP_INCLUDE_DIR OR NOT PPI_CLP_LIBRARY OR NOT PPI_COINUTILS_LIBRARY)
  message(FATAL_ERROR "COIN-OR Clp not found (ClpSimplex.hpp: ${PPI_CLP_INCLUDE_DIR}, libClp: ${PPI_CLP_LIBRARY}, "
                      "libCoinUtils: ${PPI_COINUTILS_LIBRARY}). Install coinor-libclp-dev (tools/setup.sh does), "
                      "or set PPI_CLP_INCLUDE_DIR, PPI_CLP_LIBRARY and PPI_COINUTILS_LIBRARY.")
endif()
mark_as_advanced(PPI_CLP_INCLUDE_DIR PPI_CLP_LIBRARY PPI_COINUTILS_LIBRARY)
message(STATUS "COIN-OR Clp: ${PPI_CLP_LIBRARY} (headers in ${PPI_CLP_INCLUDE_DIR})")
# SYSTEM: Clp's headers are not warning-clean under -Wall -Wextra -Wpedantic -Werror.
# PRIVATE: only lp_solver.cpp includes them; the public header is Clp-free.
target_include_directories(ppi_lib SYSTEM PRIVATE ${PPI_CLP_INCLUDE_DIR})
target_link_libraries(ppi_lib PUBLIC ${PPI_CLP_LIBRARY} ${PPI_COINUTILS_LIBRARY})
