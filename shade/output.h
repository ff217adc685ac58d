#pragma once
// Writing a rendered preview: scene-linear EXR as rendered, anything else (PNG, TIFF, JPEG)
// display-referred through the OpenColorIO display transform (shade/colour.h).
#include "core/image.h"
#include "shade/colour.h"

#include <string>

namespace relief {

struct PreviewWriteOptions {
    ColourOptions colour;
    bool alpha = false;  ///< display-referred outputs: keep the coverage channel
    int bits = 8;        ///< display-referred outputs: 8 or 16 bits per channel
    std::string job_key; ///< stored as relief:job-key when not empty (jobs/job_key.h)
};

/// True for .exr (case-insensitive): the file gets scene-linear half RGBA.
bool is_linear_output(const std::string& path);

/// Writes `linear` (RGBA, scene-linear) to `path` atomically: .exr as is (half), others
/// through the display transform, RGB (or RGBA with options.alpha), options.bits deep.
void write_preview(const std::string& path, const Image& linear, const PreviewWriteOptions& options = {});
/// The same, converting `linear` in place instead of a copy (it is consumed): what the CLI
/// uses for its last output, sparing a full-size image (page faults cost on big previews).
void write_preview(const std::string& path, Image&& linear, const PreviewWriteOptions& options = {});

}  // namespace relief
