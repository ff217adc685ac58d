#include <fmt/format.h>  // before any OpenImageIO header (debian-deps.md, trap D)

#include "core/image_io.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_metadata_oiio.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

namespace relief {

const char* to_string(PixelType t) {
    switch (t) {
        case PixelType::UInt8: return "uint8";
        case PixelType::UInt16: return "uint16";
        case PixelType::Half: return "half";
        case PixelType::Float: return "float";
    }
    return "?";
}

namespace {


// OpenImageIO's name for the format that writes `path` ("png", "openexr", "tiff", ...; "tiff"
// for .tx too), or "" when none does.
std::string format_of(const std::string& path) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        (void)OIIO::geterror();
        return "";
    }
    return out->format_name();
}

// The sample types a format stores (first: what default_pixel_type picks).
std::vector<PixelType> storable_types(const std::string& format) {
    if (format == "png" || format == "dpx" || format == "pnm") return {PixelType::UInt16, PixelType::UInt8};
    if (format == "openexr") return {PixelType::Half, PixelType::Float};
    if (format == "tiff") return {PixelType::UInt16, PixelType::UInt8, PixelType::Half, PixelType::Float};
    if (format == "hdr") return {PixelType::Float};
    return {PixelType::UInt8};
}

OIIO::TypeDesc to_typedesc(PixelType t) {
    switch (t) {
        case PixelType::UInt8: return OIIO::TypeDesc::UINT8;
        case PixelType::UInt16: return OIIO::TypeDesc::UINT16;
        case PixelType::Half: return OIIO::TypeDesc::HALF;
        case PixelType::Float: return OIIO::TypeDesc::FLOAT;
    }
    return OIIO::TypeDesc::FLOAT;
}

// A hash-based uniform value in [0,1) per (x, y, channel): dithering that does not depend
// on thread count or order.
float hash_unit(uint32_t x, uint32_t y, uint32_t c) {
    uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ c * 0xcb1ab31fu;
    h ^= h >> 16; h *= 0x7feb352du; h ^= h >> 15; h *= 0x846ca68bu; h ^= h >> 16;
    return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

template <class T>
std::vector<T> quantize(const Image& img, bool dither,
                        ImageWriteOptions::DitherNoise noise = ImageWriteOptions::DitherNoise::Triangular) {
    const bool rectangular = noise == ImageWriteOptions::DitherNoise::Rectangular;
    constexpr float kMax = static_cast<float>(std::numeric_limits<T>::max());
    std::vector<T> out(img.pixels.size());
    for (int y = 0; y < img.height; ++y) {
        for (int x = 0; x < img.width; ++x) {
            for (int c = 0; c < img.channels; ++c) {
                const std::size_t i = img.index(x, y, c);
                float v = img.pixels[i];
                if (!std::isfinite(v)) v = 0.0f;
                v = std::clamp(v, 0.0f, 1.0f) * kMax;
                if (dither) {
                    // Triangular PDF over (-1, 1) steps: removes banding without bias;
                    // rectangular over [-0.5, 0.5): keeps values that are on a step.
                    const float r = rectangular ? hash_unit(x, y, 2 * c) - 0.5f
                                                : hash_unit(x, y, 2 * c) + hash_unit(x, y, 2 * c + 1) - 1.0f;
                    v += r;
                }
                out[i] = static_cast<T>(std::clamp(std::lround(v), 0L, static_cast<long>(kMax)));
            }
        }
    }
    return out;
}

// TIFF and some other formats drop arbitrary attributes, so relief metadata also travels
// in the ImageDescription as "relief-metadata key=value;key=value".
constexpr const char* kDescriptionPrefix = "relief-metadata ";

std::string encode_description(const std::map<std::string, std::string>& attributes) {
    std::string d = kDescriptionPrefix;
    bool first = true;
    for (const auto& [k, v] : attributes) {
        if (!first) d += ';';
        d += k + "=" + v;
        first = false;
    }
    return d;
}


// "YYYY:MM:DD HH:MM:SS" (TIFF/Exif form, UTC) of $SOURCE_DATE_EPOCH, or "" when it is unset
// or not a whole number of seconds.
std::string source_date_time() {
    const char* env = std::getenv("SOURCE_DATE_EPOCH");
    if (!env || !*env) return "";
    long long secs = 0;
    const char* end = env + std::strlen(env);
    const auto r = std::from_chars(env, end, secs);
    if (r.ec != std::errc() || r.ptr != end || secs < 0) return "";
    const std::time_t t = static_cast<std::time_t>(secs);
    std::tm tm{};
    if (!gmtime_r(&t, &tm)) return "";
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &tm);
    return buf;
}

// Tiles and MIP levels: only where the format has them, and levels of the sizes OpenEXR
// and TIFF readers expect (each max(1, floor(side / 2)) of the one above).
void check_texture_layout(const std::string& path, const OIIO::ImageOutput& out, const Image& image,
                          const ImageWriteOptions& o, const std::vector<Image>& levels) {
    if (o.tile_width < 0 || o.tile_height < 0 || (o.tile_width > 0) != (o.tile_height > 0))
        throw Error(fmt::format("{}: tile size {}x{} is not valid", path, o.tile_width, o.tile_height),
                    ErrorKind::Usage);
    if (o.tile_width > 0 && !out.supports("tiles"))
        throw Error(fmt::format("{}: {} files cannot be tiled (use .exr or .tif)", path, out.format_name()),
                    ErrorKind::Usage);
    if (levels.empty()) return;
    if (!(out.supports("mipmap") || out.supports("multiimage")) || o.tile_width == 0)
        throw Error(fmt::format("{}: {} files cannot hold MIP levels{} (use .exr or .tif)", path, out.format_name(),
                                o.tile_width == 0 ? " without tiles" : ""),
                    ErrorKind::Usage);
    int w = image.width, h = image.height;
    for (std::size_t i = 0; i < levels.size(); ++i) {
        w = std::max(1, w / 2);
        h = std::max(1, h / 2);
        if (levels[i].width != w || levels[i].height != h || levels[i].channels != image.channels ||
            levels[i].pixels.size() != std::size_t(w) * h * image.channels)
            throw Error(fmt::format("{}: MIP level {} is {}x{}x{}, expected {}x{}x{}", path, i + 1, levels[i].width,
                                    levels[i].height, levels[i].channels, w, h, image.channels),
                        ErrorKind::Internal);
    }
}

}  // namespace

void decode_relief_description(const std::string& d, Image& image) {
    if (d.rfind(kDescriptionPrefix, 0) != 0) return;
    std::size_t pos = std::string(kDescriptionPrefix).size();
    while (pos < d.size()) {
        std::size_t end = d.find(';', pos);
        if (end == std::string::npos) end = d.size();
        const std::string item = d.substr(pos, end - pos);
        const std::size_t eq = item.find('=');
        if (eq != std::string::npos) image.attributes.emplace(item.substr(0, eq), item.substr(eq + 1));
        pos = end + 1;
    }
}

PixelType default_pixel_type(const std::string& path) { return storable_types(format_of(path)).front(); }

void check_pixel_type(const std::string& path, PixelType type) {
    const std::string format = format_of(path);
    const std::vector<PixelType> ok = storable_types(format);
    if (std::find(ok.begin(), ok.end(), type) != ok.end()) return;
    std::string names;
    for (PixelType t : ok) names += std::string(names.empty() ? "" : ", ") + to_string(t);
    const std::string what = format.empty()                                   ? std::string("this format")
                             : std::string("aeiou").find(format[0]) != std::string::npos ? "an " + format + " file"
                                                                                       : "a " + format + " file";
    throw Error(fmt::format("{}: {} cannot hold {} samples (it holds {})", path, what, to_string(type), names),
                ErrorKind::Usage);
}

bool can_write_image_format(const std::string& path) {
    auto out = OIIO::ImageOutput::create(path);
    return out != nullptr;
}

bool can_write_mipmaps(const std::string& path) {
    auto out = OIIO::ImageOutput::create(path);
    // TIFF keeps MIP levels as subimages (what maketx writes and OpenImageIO reads as levels).
    return out && out->supports("tiles") && (out->supports("mipmap") || out->supports("multiimage"));
}

Image read_image(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
    if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a directory, not an image");
    // Data maps use all four channels of a PNG for data (the cosine map): read alpha as
    // stored, not premultiplied into the colour channels.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        std::string msg = OIIO::geterror();
        if (msg.empty()) msg = "not an image OpenImageIO can read";
        throw Error(path + ": cannot read image: " + msg);
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        throw Error(fmt::format("{}: image is empty ({}x{}, {} channels)", path, spec.width,
                                spec.height, spec.nchannels));
    if (spec.width > kMaxImageSide || spec.height > kMaxImageSide ||
        static_cast<long long>(spec.width) * spec.height > kMaxImagePixels)
        throw Error(fmt::format("{}: image size {}x{} exceeds the limit ({} per side, {} pixels)",
                                path, spec.width, spec.height, kMaxImageSide, kMaxImagePixels));
    if (spec.nchannels > 64)
        throw Error(fmt::format("{}: {} channels is more than relief reads (64)", path, spec.nchannels));
    if (spec.deep) throw Error(path + ": deep images are not supported");

    Image img(spec.width, spec.height, spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
        throw Error(path + ": cannot read pixels: " + in->geterror());
    for (const auto& p : spec.extra_attribs) {
        const std::string name = p.name().string();
        if (name.rfind("relief:", 0) == 0) img.attributes[name] = p.get_string();
    }
    decode_relief_description(spec.get_string_attribute("ImageDescription"), img);
    img.attributes["file:format"] = in->format_name();
    img.attributes["file:pixel_type"] = spec.format.c_str();
    in->close();
    return img;
}

void write_image(const std::string& path, const Image& image, const ImageWriteOptions& options) {
    if (image.empty()) throw Error(path + ": refusing to write an empty image", ErrorKind::Internal);
    AtomicOutput target(path);
    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw Error(path + ": no image format writes this extension", ErrorKind::Output);

    const PixelType type = options.pixel_type.value_or(default_pixel_type(path));
    check_pixel_type(path, type);
    OIIO::ImageSpec spec(image.width, image.height, image.channels, to_typedesc(type));
    if (image.channels == 2) spec.channelnames = {"R", "G"};
    add_metadata(spec, options.metadata);
    std::map<std::string, std::string> attributes = image.attributes;
    for (const auto& [k, v] : options.attributes) attributes.insert_or_assign(k, v);
    for (const auto& [k, v] : attributes)
        if (k.rfind("file:", 0) != 0) spec.attribute(k, v);
    if (!attributes.empty()) spec.attribute("ImageDescription", encode_description(attributes));
    spec.attribute("Software", std::string("relief"));
    // Reproducible files: the same inputs and options give the same bytes. OpenImageIO's
    // EXR and TIFF writers stamp the current time as DateTime unless the spec carries one;
    // relief writes SOURCE_DATE_EPOCH's time when it is set (reproducible-builds.org), else
    // an empty DateTime, which the writers keep as it is.
    spec.attribute("DateTime", source_date_time());
    spec.attribute("oiio:UnassociatedAlpha", 1);  // channel 3 is data, never premultiplied
    if (!options.color_space.empty()) spec.attribute("oiio:ColorSpace", options.color_space);
    if (options.png_compression >= 0) spec.attribute("png:compressionLevel", std::min(options.png_compression, 9));
    if (options.png_filter > 0) spec.attribute("png:filter", options.png_filter);

    // ---- tiled, MIP-mapped output (relief convert --mipmap) ------------------------------
    const std::vector<Image> no_levels;
    const std::vector<Image>& levels = options.mip_levels ? *options.mip_levels : no_levels;
    check_texture_layout(path, *out, image, options, levels);
    spec.tile_width = options.tile_width;
    spec.tile_height = options.tile_height;
    // --------------------------------------------------------------------------------------

    if (!out->open(target.temp_path(), spec))
        throw Error(path + ": cannot open for writing: " + out->geterror(), ErrorKind::Output);
    for (std::size_t level = 0; level <= levels.size(); ++level) {
        const Image& img = level == 0 ? image : levels[level - 1];
        if (level > 0) {  // the next MIP level, in the same file
            OIIO::ImageSpec ls = spec;
            ls.width = ls.full_width = img.width;
            ls.height = ls.full_height = img.height;
            // OpenEXR has MIP levels; TIFF stores them as further subimages, as maketx does.
            const auto mode = out->supports("mipmap") ? OIIO::ImageOutput::AppendMIPLevel
                                                      : OIIO::ImageOutput::AppendSubimage;
            if (!out->open(target.temp_path(), ls, mode))
                throw Error(fmt::format("{}: cannot add MIP level {}: {}", path, level, out->geterror()),
                            ErrorKind::Output);
        }
        bool ok = false;
        switch (type) {
            case PixelType::UInt8: {
                auto q = quantize<uint8_t>(img, options.dither, options.dither_noise);
                ok = out->write_image(OIIO::TypeDesc::UINT8, q.data());
                break;
            }
            case PixelType::UInt16: {
                auto q = quantize<uint16_t>(img, options.dither, options.dither_noise);
                ok = out->write_image(OIIO::TypeDesc::UINT16, q.data());
                break;
            }
            default: ok = out->write_image(OIIO::TypeDesc::FLOAT, img.pixels.data()); break;
        }
        if (!ok) throw Error(path + ": write failed: " + out->geterror(), ErrorKind::Output);
    }
    if (!out->close()) throw Error(path + ": close failed: " + out->geterror(), ErrorKind::Output);
    target.commit();
}

}  // namespace relief
