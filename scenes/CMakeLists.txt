animat_library(animat_scenes ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(animat_scenes ${ANIMAT_LINK_SCOPE} animat_neural animat_engine animat_ga
  tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

# The shipped scene files are found at run time beside the executables
# (scenes::shipped_scenes_dir(), io/shipped_scenes.hpp): every program under the build tree finds
# BUILD/share/animat/scenes, a link to this folder, and an install finds PREFIX/share/animat/scenes.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/animat)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/share/animat/scenes SYMBOLIC)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION share/animat/scenes
  FILES_MATCHING PATTERN "*.toml" PATTERN "*.json" PATTERN "README.md"
  PATTERN "include" EXCLUDE PATTERN "src" EXCLUDE)
