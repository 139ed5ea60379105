# Rendering and plots: the only place that links OpenGL (OSMesa) and cairo.
file(GLOB ANIMAT_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp)
if(ANIMAT_RENDER_SOURCES)
  add_library(animat_render STATIC ${ANIMAT_RENDER_SOURCES})
  target_include_directories(animat_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(animat_render PUBLIC animat_scenes PRIVATE PkgConfig::OSMESA PkgConfig::CAIRO PNG::PNG nlohmann_json::nlohmann_json)
  animat_warnings(animat_render)
endif()

# The command line: every tools/src/cmd_*.cpp registers one subcommand; src/report/ is the
# reproduction report the reproduce command ends with.
file(GLOB ANIMAT_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/report/*.cpp)
add_executable(animat ${ANIMAT_TOOL_SOURCES})
target_include_directories(animat PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(animat PRIVATE animat_scenes CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
if(TARGET animat_render)
  target_link_libraries(animat PRIVATE animat_render)
endif()
# Under mpirun, `animat evolve` evaluates on every rank (docs/cluster.md); without MPI it is not offered.
if(TARGET animat_ga_mpi)
  target_link_libraries(animat PRIVATE animat_ga_mpi)
  target_compile_definitions(animat PRIVATE ANIMAT_HAVE_MPI=1)
endif()
animat_warnings(animat)

# Benchmarks (Google Benchmark): every tools/bench/bench_*.cpp adds to one binary, whose main is
# tools/bench/main.cpp (Google Benchmark's, and --stage_results=FILE).
file(GLOB ANIMAT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
if(ANIMAT_BENCH_SOURCES)
  add_executable(animat_bench ${ANIMAT_BENCH_SOURCES})
  target_include_directories(animat_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/support ${CMAKE_SOURCE_DIR}/tests/support/neural)
  target_link_libraries(animat_bench PRIVATE animat_scenes animat_ga benchmark::benchmark Threads::Threads)
  if(TARGET animat_render)
    target_link_libraries(animat_bench PRIVATE animat_render)
  endif()
  animat_warnings(animat_bench)
endif()

# The MPI evaluator's benchmark (a program of its own: it runs under mpirun).
if(TARGET animat_ga_mpi)
  add_executable(animat_bench_mpi ${CMAKE_CURRENT_SOURCE_DIR}/bench/mpi/bench_mpi.cpp)
  target_include_directories(animat_bench_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench)
  target_link_libraries(animat_bench_mpi PRIVATE animat_ga_mpi animat_scenes benchmark::benchmark Threads::Threads)
  target_compile_definitions(animat_bench_mpi PRIVATE ANIMAT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  animat_warnings(animat_bench_mpi)
endif()

# The Python module (`import animat`), over the same libraries: tools/python.
add_subdirectory(python)
