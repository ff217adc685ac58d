# libFuzzer targets (-DRELIEF_FUZZ=ON with clang; scripts/fuzz.sh configures and runs them).
# The libraries are compiled with -fsanitize=fuzzer-no-link (coverage) by the caller's flags.
foreach(_t fuzz_mesh fuzz_gltf fuzz_image fuzz_bake_height)
  add_executable(${_t} ${CMAKE_CURRENT_SOURCE_DIR}/${_t}.cpp)
  target_link_libraries(${_t} PRIVATE relief_jobs relief_shade relief_bake relief_mesh relief_core fmt::fmt TBB::tbb)
  target_link_options(${_t} PRIVATE -fsanitize=fuzzer)
endforeach()
