file(GLOB ANIMAT_SCENES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(animat_scenes STATIC ${ANIMAT_SCENES_SOURCES})
add_library(animat::scenes ALIAS animat_scenes)
target_include_directories(animat_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(animat_scenes PUBLIC animat_neural animat_engine PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
animat_warnings(animat_scenes)
# Shipped scene files are found here when no path is given.
target_compile_definitions(animat_scenes PRIVATE ANIMAT_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
