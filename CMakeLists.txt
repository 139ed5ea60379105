cmake_minimum_required(VERSION 3.25)
project(animat VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The Python module (tools/python) links the static libraries into a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANIMAT_WERROR "Treat warnings in animat's own code as errors" ON)
option(ANIMAT_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; tools/scripts/animat fuzz)" OFF)

# Warnings apply to the project's own targets only, never to third-party headers (found as SYSTEM).
function(animat_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
  if(ANIMAT_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  # No silent contraction into FMA: results must not depend on what the compiler chose to fuse.
  # Where a fused multiply-add is wanted (the neural kernels) it is written out
  # (neural/src/vec_exp.hpp, fmadd), so every instruction set computes the same bits.
  target_compile_options(${target} PRIVATE -ffp-contract=off)
  # Position-independent code (above) without its cost: a function of the project is never
  # replaced at load time, so calls within a library may be inlined as in an executable.
  target_compile_options(${target} PRIVATE -fno-semantic-interposition)
endfunction()

# A library per top-level folder; a folder whose sources have not arrived yet is an empty
# interface library so the rest of the tree still configures.
function(animat_library name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/src/*.cpp ${dir}/src/*/*.cpp)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${dir}/include)
    animat_warnings(${name})
    set(scope PUBLIC)
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${dir}/include)
    set(scope INTERFACE)
  endif()
  set(ANIMAT_LINK_SCOPE ${scope} PARENT_SCOPE)
endfunction()

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(PNG REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

add_subdirectory(neural)
add_subdirectory(engine)
add_subdirectory(ga)
add_subdirectory(scenes)
add_subdirectory(tools)

enable_testing()
add_subdirectory(tests)
if(ANIMAT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
