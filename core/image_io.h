#pragma once
// Reading and writing images through OpenImageIO. Writes are atomic: the file is written
// under a temporary name in the destination directory and renamed over the target only
// when complete, so an existing output is never left half-overwritten.
#include "core/image.h"
#include "core/image_metadata.h"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace relief {

/// Sample type of a written file.
enum class PixelType { UInt8, UInt16, Half, Float };
const char* to_string(PixelType t);

struct ImageWriteOptions {
    /// Stored sample type; unset: the one the format stores best (`default_pixel_type`).
    /// A type the format cannot hold (float in a PNG) is an error (check_pixel_type), never
    /// a silent substitute.
    std::optional<PixelType> pixel_type;
    /// Add triangular-PDF noise of one quantization step before rounding to 8 or 16 bits,
    /// which turns banding into fine grain. Deterministic (seeded by texel position).
    bool dither = false;
    /// The noise `dither` adds. Triangular: two uniforms, (-1, 1) step, noise independent
    /// of the signal, but values already on a step move too (and are biased at 0 and 1).
    /// Rectangular: one uniform, [-0.5, 0.5) step: unbiased, and a value on a step stays
    /// exactly there, which data maps want (a flat normal's z = 1 stays 1; relief convert).
    enum class DitherNoise { Triangular, Rectangular };
    DitherNoise dither_noise = DitherNoise::Triangular;
    /// Colour space recorded in the file ("oiio:ColorSpace"); empty records none. Data
    /// maps (normals, heights) are written as "Linear" by their writers, previews "sRGB".
    std::string color_space;
    /// zlib level for PNG, 0..9; -1 = OpenImageIO's default (6). Baked maps use 2 by default
    /// (--png-compression): a 2048^2 16-bit normal map writes ~4.5x faster than at the
    /// default for ~5.5 % more bytes (docs/bake.md, "Writing PNG").
    int png_compression = -1;
    /// libpng row filters to try ("png:filter": 8 none, 16 sub, 32 up, 64 average, 128 Paeth,
    /// or a sum); -1 = libpng's adaptive choice over all five. Smooth data maps compress as
    /// well with "up" alone, at less CPU.
    int png_filter = -1;
    /// PNG through libpng (OpenImageIO's writer, one thread) instead of relief's encoder
    /// (core/png_write.h, all cores): for comparisons. Other colour spaces than "Linear" and
    /// none always go through OpenImageIO.
    bool png_via_oiio = false;
    /// Metadata stored besides the image's own attributes (same key: these win).
    std::map<std::string, std::string> attributes;
    /// Typed metadata (carried over from another file, or texture attributes such as
    /// fovcot), written before the string attributes above, which win on a clash.
    std::vector<MetadataItem> metadata;
    /// Tiled output (OpenEXR, TIFF): tile size in texels; 0 writes scanlines.
    int tile_width = 0, tile_height = 0;
    /// MIP-mapped output (OpenEXR, TIFF; needs tiles): the levels below the image, each
    /// max(1, floor(side / 2)) of the one above, with the image's channel count. Not owned.
    const std::vector<Image>* mip_levels = nullptr;
};

/// Throws relief::Error (Usage) naming the path, the format and the sample types it holds
/// when the format of `path` cannot store `type` (PNG: 8, 16; OpenEXR: half, float; TIFF:
/// 8, 16, half, float; JPEG, BMP, Targa, WebP and formats relief does not know: 8).
void check_pixel_type(const std::string& path, PixelType type);

/// The sample type the format writing `path` (OpenImageIO's writer for it: a .tx is a TIFF) stores
/// best: 16-bit for PNG/TIFF, half for EXR, float for HDR, 8-bit for the rest.
PixelType default_pixel_type(const std::string& path);

/// Largest width or height accepted on read, and largest pixel count (2^28 = 16k x 16k).
constexpr long long kMaxImageSide = 65536;
constexpr long long kMaxImagePixels = 1LL << 28;
/// Most channels accepted on read.
constexpr int kMaxImageChannels = 64;

/// Reads every channel of the first subimage as float. Throws relief::Error (kind Input)
/// naming the file when it is missing, empty, unreadable, larger than the limits above, when
/// its header claims more pixel data than its size could hold at the format's best
/// compression (PNG 1032:1, LZW TIFF 2731:1, uncompressed TIFF/EXR 1:1, ...: refused before
/// anything is allocated), or when OpenImageIO reports any error while decoding (a truncated
/// or corrupt file, even where it still returned pixels). Throws kind Usage when the image
/// does not fit the memory budget (core/memory_budget.h). Relief metadata ("relief:*"
/// attributes) is returned in Image::attributes.
Image read_image(const std::string& path);

/// Adds the relief metadata an ImageDescription mirrors ("relief-metadata key=value;...",
/// what write_image stores for formats that drop other attributes) to image.attributes;
/// keys already there stay. Any other description is ignored.
void decode_relief_description(const std::string& description, Image& image);

/// What a file's header says, without reading its pixels (for memory estimates).
struct ImageHeader {
    int width = 0, height = 0, channels = 0;
    int bytes_per_sample = 1;
};
/// Throws relief::Error (Input) naming the file like read_image() when it cannot be opened.
ImageHeader read_image_header(const std::string& path);

/// Writes atomically (core/atomic_file.h) through a proxy whose every write(2) is checked:
/// throws relief::Error (kind Output) naming the path and the reason on any failure (a full
/// disk, a file-size limit, an I/O error, OpenImageIO's own error string after each call, the
/// close, the fsync, the rename); the previous file at `path` is then untouched and no
/// temporary is left. Attributes are stored as file metadata.
void write_image(const std::string& path, const Image& image, const ImageWriteOptions& options = {});

/// True if relief writes files with this path's extension: OpenImageIO has a writer for it
/// that writes through an IOProxy (png, exr, tif, jpg, bmp, tga, hdr, dpx, webp, ...; not
/// fits, heif, ico, rla, sgi, zfile, whose writers use stdio directly).
bool can_write_image_format(const std::string& path);

/// True if OpenImageIO writes tiled, MIP-mapped files of this path's format (OpenEXR, TIFF).
bool can_write_mipmaps(const std::string& path);

}  // namespace relief
