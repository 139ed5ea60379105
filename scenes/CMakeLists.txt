# scenes/ is one static library per concern, each built from its own folder of src/ and listed
# here from the bottom up: a concern links the one below it and the lower modules it uses, and
# its objects use nothing of a concern above it (checked on the archives as built:
# layering.scenes_<concern>, tests/check_concerns.cmake). The public headers stay in one folder,
# include/animat/scenes/; ANIMAT_SCENES_HEADERS says which concern each belongs to (the CTest
# layering.scenes_includes holds every source and header to including its own concern's headers
# and those below). animat_scenes is all of them: what the tools, the tests and the Python module link.
set(ANIMAT_SCENES_CONCERNS io scene measure sim stages jobs CACHE INTERNAL "scenes/src/ concerns, bottom up")
set(ANIMAT_SCENES_HEADERS
  "io: interrupt output text io/read_file"
  "scene: scene schema io/shipped_scenes"
  "measure: trace gait locomotion"
  "sim: wiring controller salamander loop experiment summary metrics compare sweep response"
  "stages: problem evolution_stage walking_problem fitness"
  "jobs: jobs table1"
  CACHE INTERNAL "the concern of each public header of scenes/")
function(animat_scenes_concern concern)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${concern}/*.cpp)
  if(NOT sources)
    message(FATAL_ERROR "scenes/src/${concern}/ holds no source: every concern of ANIMAT_SCENES_CONCERNS has one")
  endif()
  add_library(animat_scenes_${concern} STATIC ${sources})
  target_include_directories(animat_scenes_${concern} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(animat_scenes_${concern} PUBLIC ${ARGN})
  animat_warnings(animat_scenes_${concern})
endfunction()
animat_scenes_concern(io animat_ga)
animat_scenes_concern(scene animat_scenes_io animat_neural animat_engine tomlplusplus::tomlplusplus)
animat_scenes_concern(measure animat_scenes_scene)
animat_scenes_concern(sim animat_scenes_measure nlohmann_json::nlohmann_json)
animat_scenes_concern(stages animat_scenes_sim animat_ga)
animat_scenes_concern(jobs animat_scenes_stages)
add_library(animat_scenes INTERFACE)
target_link_libraries(animat_scenes INTERFACE animat_scenes_jobs)

# The shipped scene files are found at run time beside the executables
# (scenes::shipped_scenes_dir(), io/shipped_scenes.hpp): every program under the build tree finds
# BUILD/share/animat/scenes, a link to this folder, and an install finds PREFIX/share/animat/scenes.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/animat)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/share/animat/scenes SYMBOLIC)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION share/animat/scenes
  FILES_MATCHING PATTERN "*.toml" PATTERN "*.json" PATTERN "README.md"
  PATTERN "include" EXCLUDE PATTERN "src" EXCLUDE)
