find_package(GTest CONFIG REQUIRED)
file(GLOB _test_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# tests/support: helpers the test files share (only *_test.cpp hold suites).
file(GLOB _support_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_executable(relief_tests ${_test_src} ${_support_src})
target_link_libraries(relief_tests PRIVATE relief_cli relief_jobs relief_shade relief_bake relief_mesh relief_core
  GTest::gtest_main fmt::fmt TBB::tbb nlohmann_json::nlohmann_json)
target_compile_definitions(relief_tests PRIVATE
  RELIEF_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  RELIEF_BINARY="$<TARGET_FILE:relief>"
  RELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RELIEF_PROJECT_VERSION="${PROJECT_VERSION}")
relief_warnings(relief_tests)
add_dependencies(relief_tests relief)

# One ctest entry per test suite, not per test: every process that links these libraries
# pays ~0.4 s of start-up (debian-deps.md, trap G), so per-test processes would dominate.
set(_suites "")
foreach(_f ${_test_src})
  file(STRINGS ${_f} _lines REGEX "^(TEST|TEST_F|TEST_P)\\([A-Za-z0-9_]+,")
  foreach(_l ${_lines})
    string(REGEX REPLACE "^TEST(_F|_P)?\\(([A-Za-z0-9_]+),.*" "\\2" _s "${_l}")
    list(APPEND _suites ${_s})
  endforeach()
endforeach()
list(REMOVE_DUPLICATES _suites)
foreach(_s ${_suites})
  add_test(NAME ${_s} COMMAND relief_tests --gtest_filter=${_s}.*:*/${_s}.*
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# relief batch --shard through GNU parallel (Debian's parallel): 4 shards = one unsharded run.
add_test(NAME BatchGnuParallel COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/batch_parallel.sh $<TARGET_FILE:relief>)
