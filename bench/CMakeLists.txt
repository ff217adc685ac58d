# relief_benchlib: the benchmark families (reference and fast variants of every method, in
# scalar and batch layouts), the timing harness, the error studies, the stability sweeps,
# the CSV/JSON reports and the gnuplot charts. Linked into `relief` (relief bench) and into
# `relief_bench` (the same kernels through Google Benchmark). Always built: `relief bench`
# needs it even when RELIEF_BUILD_BENCH is OFF.
file(GLOB _benchlib_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp)
add_library(relief_benchlib STATIC ${_benchlib_src})
target_include_directories(relief_benchlib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(relief_benchlib
  PUBLIC relief_shade relief_bake relief_mesh relief_core
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json TBB::tbb)
# Same floating-point flags as relief_shade (-fno-math-errno: sqrt without errno, inlined
# and vectorizable; -fno-trapping-math: selects if-convert; neither changes a value, and
# not -ffast-math). The scalar forms are compiled with auto-vectorization off, so "scalar"
# means one element at a time.
target_compile_options(relief_benchlib PRIVATE -fno-math-errno -fno-trapping-math)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/lib/scalar_kernels.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-tree-vectorize;-fno-tree-slp-vectorize")
relief_warnings(relief_benchlib)
# What the reports say the code was compiled with.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bench_bt)
get_target_property(_bench_shade_opts relief_shade COMPILE_OPTIONS)
list(FILTER _bench_shade_opts EXCLUDE REGEX "^-W")
list(JOIN _bench_shade_opts " " _bench_shade_opts)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bench_bt}}" _bench_flags)
target_compile_definitions(relief_benchlib PRIVATE
  RELIEF_BENCH_BUILD="${CMAKE_BUILD_TYPE}: ${_bench_flags}, relief_shade adds ${_bench_shade_opts}, scalar forms add -fno-tree-vectorize -fno-tree-slp-vectorize")

# `relief bench` (cli/cmd_bench.cpp) and the harness tests (tests/bench_harness_test.cpp).
target_link_libraries(relief_cli PUBLIC relief_benchlib)
if(TARGET relief_tests)
  target_link_libraries(relief_tests PRIVATE relief_benchlib)
endif()

if(RELIEF_BUILD_BENCH)
  find_package(benchmark CONFIG REQUIRED)
  # One benchmark executable; each method family adds its own *_bench.cpp here.
  file(GLOB _bench_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
  if(_bench_src)
    # The executable's memory policy (cli/huge_pages.cpp: transparent huge pages for large
    # allocations) so the loading benchmarks see the page-fault costs `relief` itself sees.
    add_executable(relief_bench ${_bench_src} ${PROJECT_SOURCE_DIR}/cli/huge_pages.cpp)
    target_link_libraries(relief_bench PRIVATE relief_benchlib relief_shade relief_bake relief_mesh relief_core
      benchmark::benchmark_main fmt::fmt TBB::tbb OpenImageIO::OpenImageIO)
    relief_warnings(relief_bench)
  endif()
endif()

# relief_make_sculpt: the 4-million-triangle asset of docs/bake.md's whole-bake figures.
add_executable(relief_make_sculpt ${CMAKE_CURRENT_SOURCE_DIR}/make_sculpt.cpp)
target_link_libraries(relief_make_sculpt PRIVATE relief_mesh relief_core fmt::fmt)
relief_warnings(relief_make_sculpt)
