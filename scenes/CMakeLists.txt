animat_library(animat_scenes ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(animat_scenes ${ANIMAT_LINK_SCOPE} animat_neural animat_engine animat_ga
  tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
# Shipped scene files are found here when a scene names another by a relative path.
target_compile_definitions(animat_scenes PRIVATE ANIMAT_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
