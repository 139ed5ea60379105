include(GoogleTest)
# One executable per tests/test_*.cpp (default suite) and tests/long_*.cpp (label "long", run
# separately with `tools/scripts/animat test-long`). Each test belongs to one module, named by its file
# name, and links that module's library and nothing above it, so a layering slip (a neural test
# including an engine header, say) fails the build:
#   test_neural_* test_neuron*   animat_neural  + support/neural (header-only, neural only)
#   test_engine_*                animat_engine
#   test_scene_*                 animat_scenes  + support (paths, synthetic traces)
#   test_render* test_plot*      animat_render  + support
#   test_ga_*                    animat_ga      + support headers (header-only)
#   test_cli_*                   runs the animat executable (support/cli): depends on it
# and long_<module>_*.cpp likewise. A test file that names no module is a configure error.
set(ANIMAT_SUPPORT ${CMAKE_CURRENT_SOURCE_DIR}/support)

# Neural-only helpers: the plain reference network, a CPG run with its analysis.
add_library(animat_test_neural INTERFACE)
target_include_directories(animat_test_neural INTERFACE ${ANIMAT_SUPPORT}/neural)
target_link_libraries(animat_test_neural INTERFACE animat_neural)

# GA test helpers (header-only, none of the simulator): the support folder's headers, nothing
# linked, so one that needs a simulator module does not compile in a ga test.
add_library(animat_test_ga INTERFACE)
target_include_directories(animat_test_ga INTERFACE ${ANIMAT_SUPPORT})

# Paths, scratch folders, files, shell commands: none of animat's libraries. Its headers that
# need a module (synthetic_trace.hpp: scenes) only compile where that module is linked.
add_library(animat_test_support STATIC ${ANIMAT_SUPPORT}/paths.cpp)
target_include_directories(animat_test_support PUBLIC ${ANIMAT_SUPPORT})
target_compile_definitions(animat_test_support PRIVATE ANIMAT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
animat_warnings(animat_test_support)

# The animat executable, for the CLI tests alone.
add_library(animat_test_cli STATIC ${ANIMAT_SUPPORT}/cli.cpp)
target_link_libraries(animat_test_cli PUBLIC animat_test_support PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(animat_test_cli PRIVATE ANIMAT_BINARY="$<TARGET_FILE:animat>")
animat_warnings(animat_test_cli)

# The module of a test file from its name (without test_/long_); "" if it names none.
function(animat_test_module name out)
  string(REGEX REPLACE "^(test|long)_" "" stem ${name})
  set(module "")
  if(stem MATCHES "^neural_" OR stem MATCHES "^neuron")
    set(module neural)
  elseif(stem MATCHES "^engine_")
    set(module engine)
  elseif(stem MATCHES "^scene_")
    set(module scene)
  elseif(stem MATCHES "^render" OR stem MATCHES "^plot")
    set(module render)
  elseif(stem MATCHES "^ga_")
    set(module ga)
  elseif(stem MATCHES "^cli_")
    set(module cli)
  endif()
  set(${out} ${module} PARENT_SCOPE)
endfunction()

function(animat_test file label)
  get_filename_component(name ${file} NAME_WE)
  animat_test_module(${name} module)
  if(module STREQUAL "neural")
    set(libs animat_neural animat_test_neural)
  elseif(module STREQUAL "engine")
    set(libs animat_engine)
  elseif(module STREQUAL "scene")
    set(libs animat_scenes animat_test_support)
  elseif(module STREQUAL "render")
    set(libs animat_render animat_test_support)
  elseif(module STREQUAL "ga")
    if(NOT TARGET animat_ga)
      message(FATAL_ERROR "tests/${name}.cpp is a ga test but there is no animat_ga library (ga/)")
    endif()
    set(libs animat_ga animat_test_ga)
  elseif(module STREQUAL "cli")
    # The CLI tests read what the command wrote with the modules' own readers.
    set(libs animat_render animat_test_cli)
  else()
    message(FATAL_ERROR "tests/${name}.cpp names no module: call it test_<module>_*.cpp or "
                        "long_<module>_*.cpp with <module> one of neural, engine, scene, render, ga, cli "
                        "(tests/CMakeLists.txt)")
  endif()
  add_executable(${name} ${file})
  target_link_libraries(${name} PRIVATE ${libs} GTest::gtest_main)
  # The fuzz targets' corpora, replayed by test_*_fuzz_corpus.cpp through the targets' entries.
  target_compile_definitions(${name} PRIVATE ANIMAT_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus")
  if(module STREQUAL "cli")
    add_dependencies(${name} animat)
  endif()
  animat_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  set_property(GLOBAL APPEND PROPERTY ANIMAT_TESTS_${module} ${name})
endfunction()

file(GLOB ANIMAT_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(f ${ANIMAT_UNIT_TESTS})
  animat_test(${f} unit)
endforeach()
file(GLOB ANIMAT_LONG_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/long_*.cpp)
foreach(f ${ANIMAT_LONG_TESTS})
  animat_test(${f} long)
endforeach()

# The Python module's tests (tests/python/test_*.py, pytest): one CTest per file, in the default
# suite, run by the interpreter the module was built for with the build tree's package on
# PYTHONPATH. A file that collects no test makes pytest exit with 5, which fails like any other
# non-zero status.
if(TARGET animat_python)
  get_property(python GLOBAL PROPERTY ANIMAT_PYTHON_EXECUTABLE)
  file(GLOB ANIMAT_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  # `cmake --install` into a scratch prefix, for test_python_install.py.
  set(install_prefix ${CMAKE_CURRENT_BINARY_DIR}/python_install)
  add_test(NAME python.install COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${install_prefix})
  set_tests_properties(python.install PROPERTIES LABELS "unit;python" FIXTURES_SETUP animat_python_installed)
  foreach(f ${ANIMAT_PYTHON_TESTS})
    get_filename_component(name ${f} NAME_WE)
    add_test(NAME python.${name}
             COMMAND ${python} -m pytest -q -p no:cacheprovider ${f}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python.${name} PROPERTIES LABELS "unit;python"
      ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:animat_python>/..;ANIMAT_SOURCE_DIR=${CMAKE_SOURCE_DIR};ANIMAT_BINARY=$<TARGET_FILE:animat>;ANIMAT_PYTHON_INSTALLED=${install_prefix}/${ANIMAT_PYTHON_INSTALL_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
  set_tests_properties(python.test_python_install PROPERTIES FIXTURES_REQUIRED animat_python_installed)
endif()

# The layering, checked on what was built: a neural test's link line and executable hold nothing
# of engine, scenes, render, ODE, OSMesa or cairo; an engine test's nothing of neural, scenes,
# render, OSMesa or cairo; a ga test's nothing of the simulator (tests/check_layering.cmake). layering.detects_a_slip runs the neural
# rule on an engine test and passes only if the checker reports the engine code it holds.
set(ANIMAT_NEURAL_FORBIDDEN "animat_engine;animat_scenes;animat_render;libode;OSMesa;cairo;animat::engine::;animat::scenes::;animat::tools::;dWorldStep")
set(ANIMAT_ENGINE_FORBIDDEN "animat_neural;animat_scenes;animat_render;OSMesa;cairo;animat::neural::;animat::scenes::;animat::tools::")
set(ANIMAT_GA_FORBIDDEN "animat_neural;animat_engine;animat_scenes;animat_render;libode;OSMesa;cairo;animat::neural::;animat::engine::;animat::scenes::;animat::tools::;dWorldStep")
function(animat_layering_check test_name target forbidden)
  add_test(NAME ${test_name}
           COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:${target}>
                   -DLINK_TXT=${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/${target}.dir/link.txt
                   "-DFORBIDDEN=${forbidden}" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
  set_tests_properties(${test_name} PROPERTIES LABELS "unit;layering")
endfunction()
get_property(neural_tests GLOBAL PROPERTY ANIMAT_TESTS_neural)
get_property(engine_tests GLOBAL PROPERTY ANIMAT_TESTS_engine)
get_property(ga_tests GLOBAL PROPERTY ANIMAT_TESTS_ga)
foreach(t ${neural_tests})
  animat_layering_check(layering.${t} ${t} "${ANIMAT_NEURAL_FORBIDDEN}")
endforeach()
foreach(t ${engine_tests})
  animat_layering_check(layering.${t} ${t} "${ANIMAT_ENGINE_FORBIDDEN}")
endforeach()
foreach(t ${ga_tests})
  animat_layering_check(layering.${t} ${t} "${ANIMAT_GA_FORBIDDEN}")
endforeach()
if(engine_tests)
  list(GET engine_tests 0 t)
  animat_layering_check(layering.detects_a_slip ${t} "${ANIMAT_NEURAL_FORBIDDEN}")
  set_tests_properties(layering.detects_a_slip PROPERTIES PASS_REGULAR_EXPRESSION "'animat::engine::' \\(symbols\\)")
endif()

# The concerns of scenes/ (scenes/CMakeLists.txt), checked as built: layering.scenes_<concern>
# holds each concern's archive to using no symbol that a concern it does not reach, the renderer
# or the MPI evaluator defines, nor any of tools/ (tests/check_concerns.cmake);
# layering.scenes_includes holds every file of scenes/ to including only headers of the concerns
# it reaches (tests/check_concern_includes.cmake). Each has a detects_a_slip twin run as if
# stages/ did not use sim/, which passes only if the checker reports the stages' real use of the
# simulation.
get_property(concerns GLOBAL PROPERTY ANIMAT_SCENES_CONCERNS)
set(concern_reach "")
set(concern_headers "")
foreach(c ${concerns})
  get_property(reach GLOBAL PROPERTY ANIMAT_SCENES_REACH_${c})
  get_property(headers GLOBAL PROPERTY ANIMAT_SCENES_HEADERS_${c})
  list(JOIN reach " " reach)
  list(JOIN headers " " headers)
  list(APPEND concern_reach "${c}: ${reach}")
  list(APPEND concern_headers "${c}: ${headers}")
endforeach()
# reach_entries: "concern: reached ..." for every concern; `unreached` is what `concern` may not use.
function(animat_concerns_check test_name concern reach_entries)
  set(unreached "")
  foreach(entry IN LISTS reach_entries)
    if(entry MATCHES "^${concern}: (.*)$")
      string(REPLACE " " ";" reach "${CMAKE_MATCH_1}")
    endif()
  endforeach()
  foreach(c ${concerns})
    if(NOT c IN_LIST reach)
      list(APPEND unreached "$<TARGET_FILE:animat_scenes_${c}>")
    endif()
  endforeach()
  foreach(t animat_render animat_ga_mpi)
    if(TARGET ${t})
      list(APPEND unreached "$<TARGET_FILE:${t}>")
    endif()
  endforeach()
  add_test(NAME ${test_name}
           COMMAND ${CMAKE_COMMAND} -DCONCERN=${concern} -DOWN=$<TARGET_FILE:animat_scenes_${concern}>
                   "-DUNREACHED=${unreached}" "-DFORBIDDEN=animat::tools::"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_concerns.cmake)
  set_tests_properties(${test_name} PROPERTIES LABELS "unit;layering")
endfunction()
function(animat_concern_includes_check test_name reach_entries)
  add_test(NAME ${test_name}
           COMMAND ${CMAKE_COMMAND} -DSCENES_DIR=${CMAKE_SOURCE_DIR}/scenes "-DCONCERNS=${concerns}"
                   "-DREACH=${reach_entries}" "-DHEADERS=${concern_headers}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_concern_includes.cmake)
  set_tests_properties(${test_name} PROPERTIES LABELS "unit;layering")
endfunction()
foreach(c ${concerns})
  animat_concerns_check(layering.scenes_${c} ${c} "${concern_reach}")
endforeach()
animat_concern_includes_check(layering.scenes_includes "${concern_reach}")
# The slip: stages/ as if it did not use sim/.
set(slipped_reach "")
foreach(entry IN LISTS concern_reach)
  if(entry MATCHES "^stages: ")
    string(REPLACE " sim" "" entry "${entry}")
  endif()
  list(APPEND slipped_reach "${entry}")
endforeach()
animat_concerns_check(layering.scenes_detects_a_slip stages "${slipped_reach}")
set_tests_properties(layering.scenes_detects_a_slip PROPERTIES
  PASS_REGULAR_EXPRESSION "uses animat::scenes::Experiment::[^ ]+ of libanimat_scenes_sim")
animat_concern_includes_check(layering.scenes_includes_detects_a_slip "${slipped_reach}")
set_tests_properties(layering.scenes_includes_detects_a_slip PROPERTIES
  PASS_REGULAR_EXPRESSION "src/stages/[a-z_]+\\.cpp \\(stages\\) includes animat/scenes/experiment\\.hpp of sim")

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
    # animat_test_cli: the path of the animat executable (mpi_cli_* tests run `mpirun animat evolve`).
    target_link_libraries(${name} PRIVATE animat_ga_mpi animat_test_cli GTest::gtest_main nlohmann_json::nlohmann_json)
    target_compile_definitions(${name} PRIVATE ANIMAT_MPI_DRIVER="$<TARGET_FILE:mpi_ga_driver>"
      ANIMAT_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    add_dependencies(${name} mpi_ga_driver animat)
    animat_warnings(${name})
    # CI runs as root, where Open MPI's mpirun refuses to start without these.
    gtest_discover_tests(${name} PROPERTIES LABELS mpi DISCOVERY_TIMEOUT 60
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
    # The MPI evaluator and its tests hold nothing of the simulator, like the GA.
    animat_layering_check(layering.${name} ${name} "${ANIMAT_GA_FORBIDDEN}")
  endforeach()
endif()

# The C++ style: every source of the project as clang-format makes it with .clang-format
# (tests/check_format.cmake). clang-format comes from packages.txt.
find_program(ANIMAT_CLANG_FORMAT NAMES clang-format clang-format-14)
add_test(NAME format.clang_format
         COMMAND ${CMAKE_COMMAND} "-DCLANG_FORMAT=${ANIMAT_CLANG_FORMAT}" "-DSOURCE_DIR=${CMAKE_SOURCE_DIR}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
set_tests_properties(format.clang_format PROPERTIES LABELS "unit;format")
