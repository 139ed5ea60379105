animat_library(animat_ga ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(animat_ga ${ANIMAT_LINK_SCOPE} Threads::Threads)
