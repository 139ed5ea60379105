animat_library(animat_ga ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(animat_ga ${ANIMAT_LINK_SCOPE} Threads::Threads)

# The MPI evaluator, where an MPI library is installed (Debian: openmpi-bin, libopenmpi-dev).
# The C API from C++: the deprecated C++ bindings are neither used nor linked.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_subdirectory(mpi)
endif()
