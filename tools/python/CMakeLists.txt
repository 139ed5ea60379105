# `import animat`: pybind11 bindings of scenes, the GA's stage problems and the renderer
# (docs/python.md). Built for Debian's own interpreter, /usr/bin/python3 (where python3-numpy and
# python3-pytest are), unless Python3_EXECUTABLE says otherwise: a python3 found first on PATH
# (pyenv, a virtualenv) would build a module that interpreter's numpy may not match.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the animat module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "animat: the Python module is not built: it needs pybind11-dev and python3-dev "
                 "(packages.txt; tools/scripts/animat installs them)")
  return()
endif()
set_property(GLOBAL PROPERTY ANIMAT_PYTHON_EXECUTABLE ${Python3_EXECUTABLE})
message(STATUS "animat: the Python module is built for ${Python3_EXECUTABLE} (Python ${Python3_VERSION})")

file(GLOB ANIMAT_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# animat.evolve is `animat evolve`'s own runner: the command's sources other than main.cpp and the
# subcommands (the runner and what it uses), compiled in here too.
file(GLOB ANIMAT_COMMAND_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/../src/*.cpp)
list(FILTER ANIMAT_COMMAND_PARTS EXCLUDE REGEX "/(main|cmd_[^/]*)\\.cpp$")
pybind11_add_module(animat_python MODULE NO_EXTRAS ${ANIMAT_PYTHON_SOURCES} ${ANIMAT_COMMAND_PARTS})
target_include_directories(animat_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
# The package in the build tree: build/tools/python/animat/ holds the compiled part (_animat) and
# the Python files, so PYTHONPATH=build/tools/python imports it without installing.
set(ANIMAT_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/animat)
set_target_properties(animat_python PROPERTIES OUTPUT_NAME _animat LIBRARY_OUTPUT_DIRECTORY ${ANIMAT_PYTHON_PACKAGE_DIR})
target_link_libraries(animat_python PRIVATE animat_scenes animat_ga CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
if(TARGET animat_render)
  target_link_libraries(animat_python PRIVATE animat_render)
  target_compile_definitions(animat_python PRIVATE ANIMAT_HAVE_RENDER=1)
endif()
animat_warnings(animat_python)
file(GLOB ANIMAT_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/animat/*.py)
foreach(f ${ANIMAT_PYTHON_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${ANIMAT_PYTHON_PACKAGE_DIR}/${name} COPYONLY)
endforeach()

# `cmake --install`: into the interpreter's site directory under the install prefix
# (/usr/local/lib/python3.X/dist-packages on Debian), or ANIMAT_PYTHON_INSTALL_DIR.
set(ANIMAT_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the animat package (relative to the prefix)")
install(TARGETS animat_python LIBRARY DESTINATION ${ANIMAT_PYTHON_INSTALL_DIR}/animat)
install(FILES ${ANIMAT_PYTHON_FILES} DESTINATION ${ANIMAT_PYTHON_INSTALL_DIR}/animat)
