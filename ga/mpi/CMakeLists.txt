# animat_ga_mpi: ga::Evaluator over MPI ranks. Built only where an MPI library is found; the GA
# core (animat_ga) never includes MPI.
animat_library(animat_ga_mpi ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(animat_ga_mpi PUBLIC animat_ga PRIVATE MPI::MPI_CXX Threads::Threads)
