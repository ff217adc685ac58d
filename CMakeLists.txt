cmake_minimum_required(VERSION 3.20)
project(relief VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Bake relief textures and composite relief images on the CPU")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RELIEF_WERROR "Treat warnings as errors" OFF)
option(RELIEF_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(RELIEF_BUILD_TESTS "Build the test suite" ON)
option(RELIEF_BUILD_BENCH "Build the benchmarks" ON)
option(RELIEF_FUZZ "Build the libFuzzer targets (clang; scripts/fuzz.sh)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(cmake/Dependencies.cmake)
include(cmake/Warnings.cmake)

# Each stage is a static library whose sources are the .cpp files of its folder;
# dependencies run one way: cli -> jobs -> shade -> bake -> mesh -> core.
function(relief_stage name dir)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  add_library(${name} STATIC ${_src})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  relief_warnings(${name})
endfunction()

relief_stage(relief_core core)
target_link_libraries(relief_core
  PUBLIC glm::glm
  PRIVATE OpenImageIO::OpenImageIO TBB::tbb fmt::fmt ZLIB::ZLIB)
target_compile_definitions(relief_core PRIVATE RELIEF_VERSION="${PROJECT_VERSION}")
target_compile_definitions(relief_core PUBLIC GLM_FORCE_XYZW_ONLY GLM_FORCE_CTOR_INIT)

relief_stage(relief_mesh mesh)
target_link_libraries(relief_mesh PUBLIC relief_core PRIVATE OpenMeshCore TBB::tbb fmt::fmt nlohmann_json::nlohmann_json)
target_include_directories(relief_mesh SYSTEM PRIVATE ${TINYGLTF_INCLUDE_DIR})
# TinyGLTF's implementation (mesh/tinygltf_impl.cpp) is third-party code: no warning flags.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/mesh/tinygltf_impl.cpp PROPERTIES COMPILE_OPTIONS "-w")

relief_stage(relief_bake bake)
target_link_libraries(relief_bake PUBLIC relief_mesh
  PRIVATE embree TBB::tbb OpenImageIO::OpenImageIO fmt::fmt nlohmann_json::nlohmann_json)

relief_stage(relief_shade shade)
target_link_libraries(relief_shade PUBLIC relief_bake
  PRIVATE TBB::tbb OpenImageIO::OpenImageIO PkgConfig::OCIO fmt::fmt)
# The per-span shading loops vectorize only with these two (measured with -fopt-info-vec):
#   -fno-math-errno     sqrt without errno, so gcc inlines sqrtss/sqrtps;
#   -fno-trapping-math  comparisons, min/max and selects if-convert (relief never unmasks
#                       floating-point exceptions).
# Neither changes a result: IEEE values, rounding, NaN and denormal handling stay exact.
# Not -ffast-math (no reassociation, no finite-math assumptions, no flush-to-zero).
target_compile_options(relief_shade PRIVATE -fno-math-errno -fno-trapping-math)

# jobs: the job layer between cli and the stages (bake, shade and batch jobs, their option
# tables, caches shared by the jobs of a batch).
relief_stage(relief_jobs jobs)
target_link_libraries(relief_jobs PUBLIC relief_shade
  PRIVATE TBB::tbb OpenImageIO::OpenImageIO fmt::fmt nlohmann_json::nlohmann_json)

# The command line is an OBJECT library (every cmd_*.cpp registers itself from a static
# initializer, which a static archive would drop) with relief_main(); cli/entry.cpp is the
# executable's main(). The tests link the same objects to run commands in forked children
# (tests/support/fork_relief.h): this binary takes ~0.4 s to start (trap G), too slow for the
# bad-input corpus's hundreds of runs.
file(GLOB _cli_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
# entry.cpp and huge_pages.cpp (the replacement operator new) belong to the executable only.
list(REMOVE_ITEM _cli_src ${CMAKE_CURRENT_SOURCE_DIR}/cli/entry.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli/huge_pages.cpp)
add_library(relief_cli OBJECT ${_cli_src})
target_include_directories(relief_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relief_cli PUBLIC relief_jobs relief_shade relief_bake relief_mesh relief_core
  CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json TBB::tbb)
relief_warnings(relief_cli)
add_executable(relief ${CMAKE_CURRENT_SOURCE_DIR}/cli/entry.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli/huge_pages.cpp)
target_link_libraries(relief PRIVATE relief_cli)
relief_warnings(relief)

if(RELIEF_FUZZ)
  add_subdirectory(fuzz)
endif()
if(RELIEF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# Always: bench/ holds relief_benchlib, which `relief bench` links; the Google Benchmark
# executable relief_bench is built there only with RELIEF_BUILD_BENCH.
add_subdirectory(bench)
