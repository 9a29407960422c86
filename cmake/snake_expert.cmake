# The snake's imperfect expert (stdlib/simulators/): OMPL's kinodynamic RRT (Debian: libompl-dev)
# grows the near-optimal trajectory, dlib's k-means (libdlib-dev) clusters its actions into the
# motor primitives. Included by the top-level CMakeLists.txt right after ppi_lib is declared.
find_package(ompl REQUIRED)
find_package(dlib REQUIRED)
# OMPL_LIBRARIES lists libompl, then Boost's development libraries, which Debian's libompl-dev does
# not install: libompl.so itself is linked (it brings its runtime dependencies with it).
list(GET OMPL_LIBRARIES 0 PPI_OMPL_LIBRARY)
message(STATUS "OMPL ${OMPL_VERSION}: ${PPI_OMPL_LIBRARY}; dlib ${dlib_VERSION}")
# SYSTEM: their headers are not warning-clean under -Wall -Wextra -Wpedantic -Werror; PRIVATE:
# only the .cpp files include them, the public headers are free of both.
target_include_directories(ppi_lib SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
get_target_property(PPI_DLIB_INCLUDES dlib::dlib INTERFACE_INCLUDE_DIRECTORIES)
if(PPI_DLIB_INCLUDES)
  target_include_directories(ppi_lib SYSTEM PRIVATE ${PPI_DLIB_INCLUDES})
endif()
target_link_libraries(ppi_lib PUBLIC ${PPI_OMPL_LIBRARY} dlib::dlib)
