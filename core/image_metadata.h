#pragma once
// An image file's own metadata, typed (what OpenImageIO reports in the header: strings,
// numbers, matrices), so a conversion can carry it into the file it writes, and the colour
// tags a file really carries, so a data map that says it is sRGB is noticed.
#include "core/image.h"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace relief {

/// One attribute of an image file: its name, its OpenImageIO type as text ("float",
/// "int", "string", "float[2]", "matrix", ...) and its values: `strings` for string types,
/// else the raw bytes of the values.
struct MetadataItem {
    std::string name;
    std::string type;
    std::vector<std::string> strings;
    std::vector<unsigned char> bytes;

    static MetadataItem text(std::string name, std::string value);
    static MetadataItem number(std::string name, float value);
    static MetadataItem integer(std::string name, int value);
};

/// What an image file's header says, without reading its pixels.
struct ImageFileInfo {
    std::string path;
    std::string format;      ///< OpenImageIO's format name: "png", "openexr", "tiff", "jpeg", ...
    std::string pixel_type;  ///< "uint8", "uint16", "half", "float", ...
    int width = 0, height = 0, channels = 0;
    std::vector<std::string> channel_names;
    int mip_levels = 1;                   ///< MIP levels of the first subimage
    bool tiled = false;
    std::vector<MetadataItem> metadata;   ///< every attribute, in header order
    /// The relief:* attributes, as read_image returns them (also from the ImageDescription
    /// mirror of formats that drop attributes).
    std::map<std::string, std::string> relief;
};

/// Reads the header of the first subimage. Throws relief::Error (Input) naming the file
/// when it is missing or not an image OpenImageIO reads.
ImageFileInfo read_image_file_info(const std::string& path);

/// Reads MIP level `level` (0 = the top) of the first subimage, every channel as float,
/// without metadata (tests and tools that inspect textures). Throws relief::Error (Input)
/// naming the file when it is unreadable or has no such level.
Image read_image_level(const std::string& path, int level);

/// The attributes a converted copy keeps: the file's own metadata (descriptions, authors,
/// copyrights, resolutions, Exif/IPTC/XMP, PNG text, custom EXR attributes), without what
/// describes the old file's storage or colour, or is rewritten by the writer: oiio:*,
/// relief:* (which travel in Image::attributes), format internals (png:, tiff:, jpeg:,
/// openexr:, compression, planarconfig, the texture attributes textureformat, wrapmodes,
/// fovcot, worldtocamera, worldtoscreen), Software, DateTime, ImageDescription, ICCProfile,
/// Exif:ColorSpace and the Exif pixel dimensions, and, when `colour_changed`, the EXR
/// chromaticities.
std::vector<MetadataItem> carried_metadata(const ImageFileInfo& info, bool colour_changed);

/// The file's value of attribute `name` as text, or "" when it has none.
std::string metadata_text(const ImageFileInfo& info, const std::string& name);

/// A colour tag that says the pixels are not linear, as the file carries it, or nullopt.
/// PNG: its own sRGB, gAMA (other than 1.0) and iCCP chunks, read from the file (OpenImage
/// IO 2.4 reports oiio:ColorSpace "sRGB" for every PNG without a gAMA chunk, tagged or not,
/// so its report cannot tell); JPEG: an ICC profile or Exif:ColorSpace = 1 (OpenImageIO
/// calls every JPEG sRGB); other formats: oiio:ColorSpace naming sRGB, a gamma or a
/// display space, an ICC profile, or Exif:ColorSpace = 1. The text names the tag:
/// "a PNG sRGB chunk", "a PNG gAMA chunk (gamma 2.2)", "oiio:ColorSpace 'sRGB'", ...
std::optional<std::string> nonlinear_colour_tag(const ImageFileInfo& info);

}  // namespace relief
