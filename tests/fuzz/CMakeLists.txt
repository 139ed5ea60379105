# libFuzzer targets (clang only), configured with -DANIMAT_FUZZ=ON by `tools/scripts/animat fuzz`,
# which also compiles every library with -fsanitize=fuzzer-no-link,address,undefined.
foreach(t scene trace checkpoint genome)
  add_executable(fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cpp)
  target_include_directories(fuzz_${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  animat_warnings(fuzz_${t})
endforeach()
target_link_libraries(fuzz_scene PRIVATE animat_scenes)
target_link_libraries(fuzz_trace PRIVATE animat_scenes)
target_link_libraries(fuzz_checkpoint PRIVATE animat_scenes)
target_link_libraries(fuzz_genome PRIVATE animat_scenes)
