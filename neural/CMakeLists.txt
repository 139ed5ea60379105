animat_library(animat_neural ${CMAKE_CURRENT_SOURCE_DIR})
if(TARGET animat_neural AND NOT ANIMAT_LINK_SCOPE STREQUAL "INTERFACE")
  # Lets GCC if-convert the clamps of the vectorised exp (it otherwise keeps them as branches in
  # case a comparison traps). Values are unchanged: only FP exception flags, which nothing reads.
  target_compile_options(animat_neural PRIVATE -fno-trapping-math)
  # The vector-typed helpers of the network step are internal and inlined; GCC's note that passing
  # 64-byte vectors by value would change the ABI concerns exported functions only.
  target_compile_options(animat_neural PRIVATE -Wno-psabi)
endif()
