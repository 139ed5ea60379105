animat_library(animat_engine ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(animat_engine ${ANIMAT_LINK_SCOPE} Eigen3::Eigen PkgConfig::ODE Threads::Threads)
