#include <fmt/format.h>  // before any OpenImageIO header (debian-deps.md, trap D)

#include "core/image_io.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/png_write.h"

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

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

// What the format can store, given what was asked for.
PixelType storable_type(const std::string& ext, PixelType wanted) {
    if (ext == ".png") return (wanted == PixelType::UInt8) ? PixelType::UInt8 : PixelType::UInt16;
    if (ext == ".exr") return (wanted == PixelType::Float) ? PixelType::Float : PixelType::Half;
    if (ext == ".tif" || ext == ".tiff") return wanted;
    if (ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tga") return PixelType::UInt8;
    return wanted;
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
std::vector<T> quantize(const Image& img, bool dither) {
    constexpr float kMax = static_cast<float>(std::numeric_limits<T>::max());
    std::vector<T> out(img.pixels.size());
    parallel_for(0, img.height, 16, [&](int64_t y0, int64_t y1) {
    for (int y = int(y0); y < int(y1); ++y) {
        for (int x = 0; x < img.width; ++x) {
            for (int c = 0; c < img.channels; ++c) {
                const std::size_t i = img.index(x, y, c);
                float v = img.pixels[i];
                if (!std::isfinite(v)) v = 0.0f;
                v = std::clamp(v, 0.0f, 1.0f) * kMax;
                if (dither) {
                    // Triangular PDF over (-1, 1) steps: removes banding without bias.
                    const float r = hash_unit(x, y, 2 * c) + hash_unit(x, y, 2 * c + 1) - 1.0f;
                    v += r;
                }
                out[i] = static_cast<T>(std::clamp(std::lround(v), 0L, static_cast<long>(kMax)));
            }
        }
    }
    });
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

void decode_description(const std::string& d, Image& image) {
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

}  // namespace

PixelType default_pixel_type(const std::string& path) {
    const std::string ext = lower_extension(path);
    if (ext == ".png" || ext == ".tif" || ext == ".tiff") return PixelType::UInt16;
    if (ext == ".exr") return PixelType::Half;
    return PixelType::UInt8;
}

bool can_write_image_format(const std::string& path) {
    auto out = OIIO::ImageOutput::create(path);
    return out != nullptr;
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
    decode_description(spec.get_string_attribute("ImageDescription"), img);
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

    const PixelType type = storable_type(lower_extension(path), options.pixel_type);
    // 8- and 16-bit PNG of data (linear or untagged): relief's own encoder, which deflates
    // on all cores (core/png_write.h); the same chunks OpenImageIO would write.
    if (lower_extension(path) == ".png" && image.channels <= 4 && !options.png_via_oiio &&
        (options.color_space.empty() || options.color_space == "Linear")) {
        std::map<std::string, std::string> text = image.attributes;
        for (const auto& [k, v] : options.attributes) text.insert_or_assign(k, v);
        std::erase_if(text, [](const auto& kv) { return kv.first.rfind("file:", 0) == 0; });
        const std::string description = text.empty() ? std::string() : encode_description(text);
        if (!description.empty()) text["Description"] = description;
        text["Software"] = "relief";
        if (!options.color_space.empty()) text["oiio:ColorSpace"] = options.color_space;
        PngEncoding enc;
        enc.compression = options.png_compression;
        enc.filter = options.png_filter;
        if (type == PixelType::UInt8) {
            const auto q = quantize<uint8_t>(image, options.dither);
            write_png(target.temp_path(), image.width, image.height, image.channels, 8, q, text,
                      options.color_space == "Linear", enc);
        } else {
            const auto q = quantize<uint16_t>(image, options.dither);
            write_png(target.temp_path(), image.width, image.height, image.channels, 16,
                      std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(q.data()), q.size() * 2), text,
                      options.color_space == "Linear", enc);
        }
        target.commit();
        return;
    }
    OIIO::ImageSpec spec(image.width, image.height, image.channels, to_typedesc(type));
    if (image.channels == 2) spec.channelnames = {"R", "G"};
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

    if (!out->open(target.temp_path(), spec))
        throw Error(path + ": cannot open for writing: " + out->geterror(), ErrorKind::Output);
    bool ok = false;
    switch (type) {
        case PixelType::UInt8: {
            auto q = quantize<uint8_t>(image, options.dither);
            ok = out->write_image(OIIO::TypeDesc::UINT8, q.data());
            break;
        }
        case PixelType::UInt16: {
            auto q = quantize<uint16_t>(image, options.dither);
            ok = out->write_image(OIIO::TypeDesc::UINT16, q.data());
            break;
        }
        default: ok = out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data()); break;
    }
    if (!ok) throw Error(path + ": write failed: " + out->geterror(), ErrorKind::Output);
    if (!out->close()) throw Error(path + ": close failed: " + out->geterror(), ErrorKind::Output);
    target.commit();
}

}  // namespace relief
