animat_library(animat_neural ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(animat_neural ${ANIMAT_LINK_SCOPE} Eigen3::Eigen)
