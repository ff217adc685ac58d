#pragma once
// TinyGLTF as relief configures it (mesh/tinygltf_impl.cpp says why). Every file that
// includes tiny_gltf.h includes it through this header: the switches change the class
// definitions (their default member values), which must be the same in every file.
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_FS
// (TinyGLTF 2.7 with TINYGLTF_NO_FS still uses std::ofstream in its writer without including it.)
#include <fstream>

#include <tiny_gltf.h>
