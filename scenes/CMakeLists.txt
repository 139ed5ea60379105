# scenes/ is one static library per concern, each built from its own folder of src/ alone and
# declared here from the bottom up with the concerns it uses (USES: each declared before it, so
# the arrows cannot form a cycle), the lower modules and libraries it links (LINKS) and its public
# headers (HEADERS: all stay in include/animat/scenes/, named without .hpp). Checked as built:
# layering.scenes_<concern> holds each archive to using no symbol of a concern it does not reach
# (tests/check_concerns.cmake), layering.scenes_includes every file to including only the
# headers of its concern and those it reaches (tests/check_concern_includes.cmake).
# animat_scenes is all of them: what the tools, the tests and the Python module link.
file(GLOB loose CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(loose)
  message(FATAL_ERROR "${loose}: a source of scenes/ belongs in the folder of its concern (scenes/src/<concern>/)")
endif()
set_property(GLOBAL PROPERTY ANIMAT_SCENES_CONCERNS "")
function(animat_scenes_concern concern)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "USES;LINKS;HEADERS")
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${concern}/*.cpp)
  if(NOT sources)
    message(FATAL_ERROR "scenes/src/${concern}/ holds no source: every concern has one")
  endif()
  add_library(animat_scenes_${concern} STATIC ${sources})
  target_include_directories(animat_scenes_${concern} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  animat_warnings(animat_scenes_${concern})
  # What the concern reaches: itself and, through USES, every concern below it on a path.
  set(reach ${concern})
  foreach(used IN LISTS arg_USES)
    get_property(used_reach GLOBAL PROPERTY ANIMAT_SCENES_REACH_${used})
    if(NOT used_reach)
      message(FATAL_ERROR "scenes concern ${concern} uses '${used}', which is not declared before it")
    endif()
    list(APPEND reach ${used_reach})
    target_link_libraries(animat_scenes_${concern} PUBLIC animat_scenes_${used})
  endforeach()
  list(REMOVE_DUPLICATES reach)
  target_link_libraries(animat_scenes_${concern} PUBLIC ${arg_LINKS})
  set_property(GLOBAL APPEND PROPERTY ANIMAT_SCENES_CONCERNS ${concern})
  set_property(GLOBAL PROPERTY ANIMAT_SCENES_REACH_${concern} ${reach})
  set_property(GLOBAL PROPERTY ANIMAT_SCENES_HEADERS_${concern} ${arg_HEADERS})
endfunction()
animat_scenes_concern(io LINKS animat_ga
  HEADERS interrupt output text io/read_file)
animat_scenes_concern(scene USES io LINKS animat_neural animat_engine tomlplusplus::tomlplusplus
  HEADERS scene schema io/shipped_scenes)
animat_scenes_concern(measure USES io LINKS animat_engine
  HEADERS trace gait locomotion)
animat_scenes_concern(sim USES scene measure LINKS nlohmann_json::nlohmann_json
  HEADERS wiring controller salamander loop experiment summary metrics compare sweep response)
animat_scenes_concern(stages USES sim LINKS animat_ga
  HEADERS problem evolution_stage walking_problem fitness)
animat_scenes_concern(jobs USES stages
  HEADERS jobs table1 reproduce)
animat_scenes_concern(report USES jobs LINKS nlohmann_json::nlohmann_json
  HEADERS report)
# A folder of src/ that is not declared above would go unbuilt.
file(GLOB folders LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
get_property(concerns GLOBAL PROPERTY ANIMAT_SCENES_CONCERNS)
foreach(folder IN LISTS folders)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/src/${folder} AND NOT folder IN_LIST concerns)
    message(FATAL_ERROR "scenes/src/${folder}/ is no concern: declare it in scenes/CMakeLists.txt, "
                        "animat_scenes_concern(${folder} USES <concerns> HEADERS <headers>)")
  endif()
endforeach()
add_library(animat_scenes INTERFACE)
foreach(concern IN LISTS concerns)
  target_link_libraries(animat_scenes INTERFACE animat_scenes_${concern})
endforeach()

# The shipped scene files are found at run time beside the executables
# (scenes::shipped_scenes_dir(), io/shipped_scenes.hpp): every program under the build tree finds
# BUILD/share/animat/scenes, a link to this folder, and an install finds PREFIX/share/animat/scenes.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/animat)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/share/animat/scenes SYMBOLIC)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION share/animat/scenes
  FILES_MATCHING PATTERN "*.toml" PATTERN "*.json" PATTERN "README.md"
  PATTERN "include" EXCLUDE PATTERN "src" EXCLUDE)
