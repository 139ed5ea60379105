include(GoogleTest)
# One executable per tests/test_*.cpp (default suite) and tests/long_*.cpp (label "long", run
# separately with `scripts/animat test-long`). tests/support/ holds shared test helpers, such as
# the plain reference implementation of the neural equations.
file(GLOB ANIMAT_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(animat_test_support STATIC ${ANIMAT_TEST_SUPPORT})
target_include_directories(animat_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(animat_test_support PUBLIC animat_scenes GTest::gtest)
target_compile_definitions(animat_test_support PUBLIC
  ANIMAT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ANIMAT_BINARY="$<TARGET_FILE:animat>")
animat_warnings(animat_test_support)

function(animat_test file label)
  get_filename_component(name ${file} NAME_WE)
  add_executable(${name} ${file})
  target_link_libraries(${name} PRIVATE animat_test_support GTest::gtest_main Threads::Threads)
  if(TARGET animat_render)
    target_link_libraries(${name} PRIVATE animat_render)
  endif()
  add_dependencies(${name} animat)
  animat_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

# tests/test_ga_*.cpp test the GA library alone: they link animat_ga and GoogleTest only, so
# they show that ga/ needs nothing from the simulator.
function(animat_ga_test file label)
  get_filename_component(name ${file} NAME_WE)
  add_executable(${name} ${file})
  target_link_libraries(${name} PRIVATE animat_ga GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  animat_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB ANIMAT_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(f ${ANIMAT_UNIT_TESTS})
  get_filename_component(name ${f} NAME_WE)
  if(name MATCHES "^test_ga_")
    animat_ga_test(${f} unit)
  else()
    animat_test(${f} unit)
  endif()
endforeach()
file(GLOB ANIMAT_LONG_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/long_*.cpp)
foreach(f ${ANIMAT_LONG_TESTS})
  animat_test(${f} long)
endforeach()

# The MPI evaluator (label "mpi", part of the default suite): where animat_ga_mpi was built and
# mpirun exists. tests/mpi/ga_driver.cpp is the small evolution job the tests run under mpirun.
if(TARGET animat_ga_mpi AND MPIEXEC_EXECUTABLE)
  add_executable(mpi_ga_driver ${CMAKE_CURRENT_SOURCE_DIR}/mpi/ga_driver.cpp)
  target_include_directories(mpi_ga_driver PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(mpi_ga_driver PRIVATE animat_ga_mpi animat_scenes)
  animat_warnings(mpi_ga_driver)
  file(GLOB ANIMAT_MPI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi_*.cpp)
  foreach(f ${ANIMAT_MPI_TESTS})
    get_filename_component(name ${f} NAME_WE)
    add_executable(${name} ${f})
    target_link_libraries(${name} PRIVATE animat_ga_mpi animat_test_support GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE ANIMAT_MPI_DRIVER="$<TARGET_FILE:mpi_ga_driver>"
      ANIMAT_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    add_dependencies(${name} mpi_ga_driver animat)
    animat_warnings(${name})
    # CI runs as root, where Open MPI's mpirun refuses to start without these.
    gtest_discover_tests(${name} PROPERTIES LABELS mpi DISCOVERY_TIMEOUT 60
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endforeach()
endif()
