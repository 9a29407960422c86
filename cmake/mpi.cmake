# Open MPI (Debian: libopenmpi-dev + openmpi-bin), optional: with it `mpirun -n K ppi infer|sweep`
# spreads trials over K processes (engine/ranks.hpp); without it ppi runs as one process and says
# so under mpirun. Included by the top-level CMakeLists.txt right after ppi_lib is declared.
option(PPI_MPI "Use Open MPI when it is installed" ON)
set(PPI_HAVE_MPI OFF)
if(PPI_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only (the C++ bindings are deprecated)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    set(PPI_HAVE_MPI ON)
  endif()
endif()
if(PPI_HAVE_MPI)
  message(STATUS "Open MPI: ${MPI_CXX_LIBRARIES} (mpirun: ${MPIEXEC_EXECUTABLE})")
  # Only engine/ranks.cpp includes <mpi.h>; the public headers are MPI-free.
  set_source_files_properties(${PROJECT_SOURCE_DIR}/engine/ranks.cpp PROPERTIES COMPILE_DEFINITIONS "PPI_HAVE_MPI;OMPI_SKIP_MPICXX=1")
  target_include_directories(ppi_lib SYSTEM PRIVATE ${MPI_CXX_INCLUDE_DIRS})
  target_link_libraries(ppi_lib PUBLIC ${MPI_CXX_LIBRARIES})
else()
  message(STATUS "Open MPI: not used (install libopenmpi-dev openmpi-bin for mpirun -n K ppi ...)")
endif()
