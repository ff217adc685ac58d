# How each Debian 12 package is found; see ../shared/notes/debian-deps.md for the traps.
find_package(OpenImageIO 2.4 CONFIG REQUIRED)
find_package(OpenEXR 3.1 CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
# Trap A: the OIIO target lists /usr/include/opencv4, absent without libopencv-dev.
foreach(_prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(_dirs OpenImageIO::OpenImageIO ${_prop})
  if(_dirs)
    list(FILTER _dirs EXCLUDE REGEX "opencv4")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${_prop} "${_dirs}")
  endif()
endforeach()
# Trap B: OpenColorIO's CMake config is misplaced on Debian 12; its .pc file is right.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO>=2.1)
# Trap C: OpenMesh ships no version file and un-namespaced targets.
find_package(OpenMesh CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
# Trap D: OIIO bundles fmt with exceptions off; every file includes <fmt/format.h> first.
find_package(fmt CONFIG REQUIRED)
# zlib: relief's PNG encoder deflates strips on several threads (core/png_write.h).
find_package(ZLIB REQUIRED)
# TinyGLTF 2.7 (libtinygltf-dev): only its header. Debian also ships it compiled as
# libtinygltf.so (with stb_image and file access built in); relief compiles the
# implementation itself in mesh/tinygltf_impl.cpp without image decoding and with its own
# file access, so it uses the header and must not link the library (two copies of the
# implementation).
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h)
if(NOT TINYGLTF_INCLUDE_DIR)
  message(FATAL_ERROR "tiny_gltf.h not found: install libtinygltf-dev (scripts/install-deps.sh)")
endif()
