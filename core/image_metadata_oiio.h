#pragma once
// core/image_metadata.h's items as OpenImageIO attributes (for core's own writers only;
// the rest of relief never sees OpenImageIO types).
#include <fmt/format.h>  // before any OpenImageIO header (debian-deps.md, trap D)

#include "core/image_metadata.h"

#include <OpenImageIO/imageio.h>

#include <vector>

namespace relief {

/// Sets every item on `spec` with its own type; items whose type text OpenImageIO does not
/// know, or whose byte count does not fit the type, are skipped.
void add_metadata(OIIO::ImageSpec& spec, const std::vector<MetadataItem>& items);

}  // namespace relief
