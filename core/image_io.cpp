#include <fmt/format.h>  // before any OpenImageIO header (debian-deps.md, trap D)

#include "core/image_io.h"
#include "core/quantize.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_metadata_oiio.h"
#include "core/memory_budget.h"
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
#include <mutex>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>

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

// One sample quantized to T's range (a NaN or infinity to 0), dithered by its position.
template <class T>
inline T quantize_sample(float v, int x, int y, int c, bool dither, bool rectangular) {
    constexpr float kMax = static_cast<float>(std::numeric_limits<T>::max());
    if (!std::isfinite(v)) v = 0.0f;
    v = std::clamp(v, 0.0f, 1.0f) * kMax;
    if (dither) {
        // Triangular PDF over (-1, 1) steps: removes banding without bias;
        // rectangular over [-0.5, 0.5): keeps values that are on a step.
        const float r = rectangular ? hash_unit(x, y, 2 * c) - 0.5f
                                    : hash_unit(x, y, 2 * c) + hash_unit(x, y, 2 * c + 1) - 1.0f;
        v += r;
    }
    return static_cast<T>(round_to_level(v, static_cast<int>(kMax)));
}

template <class T>
std::vector<T> quantize(const Image& img, bool dither,
                        ImageWriteOptions::DitherNoise noise = ImageWriteOptions::DitherNoise::Triangular) {
    const bool rectangular = noise == ImageWriteOptions::DitherNoise::Rectangular;
    std::vector<T> out(img.pixels.size());
    parallel_for(0, img.height, 16, [&](int64_t y0, int64_t y1) {
        for (int y = int(y0); y < int(y1); ++y)
            for (int x = 0; x < img.width; ++x)
                for (int c = 0; c < img.channels; ++c) {
                    const std::size_t i = img.index(x, y, c);
                    out[i] = quantize_sample<T>(img.pixels[i], x, y, c, dither, rectangular);
                }
    });
    return out;
}

// Row y of `img` quantized to 8 or 16 bits in PNG's layout (16-bit big-endian), the same
// values as quantize() gives.
void quantize_png_row(const Image& img, int y, int bits, bool dither, bool rectangular, uint8_t* row) {
    const float* src = img.pixels.data() + img.index(0, y, 0);
    for (int x = 0, i = 0; x < img.width; ++x)
        for (int c = 0; c < img.channels; ++c, ++i) {
            if (bits == 8) {
                row[i] = quantize_sample<uint8_t>(src[i], x, y, c, dither, rectangular);
            } else {
                const uint16_t v = quantize_sample<uint16_t>(src[i], x, y, c, dither, rectangular);
                row[2 * i] = uint8_t(v >> 8);
                row[2 * i + 1] = uint8_t(v);
            }
        }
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


// The IOProxy every image is written through: a buffered writer on the AtomicOutput's
// descriptor whose every write(2)/pwrite(2) is checked. OpenImageIO 2.4's own file proxy
// (IOFile) writes through stdio and never checks fclose(), and its PNG writer records a
// failed write only in its error string while write_image() and close() still return true:
// a PNG whose last bytes did not reach the disk was reported as written. Here the first
// failure is kept (errno) and every later call fails, whatever the writer checks.
class CheckedFileProxy final : public OIIO::Filesystem::IOProxy {
public:
    CheckedFileProxy(AtomicOutput& out) : IOProxy(out.temp_path(), IOProxy::Write), m_out(out) {
        m_buffer.reserve(kBufferSize);
    }
    using IOProxy::read;
    using IOProxy::write;
    const char* proxytype() const override { return "relief-checked-file"; }
    void close() override { flush_buffer(); }
    int64_t tell() override { return m_pos; }
    bool seek(int64_t offset) override {
        if (offset < 0) return false;
        m_pos = offset;
        return true;
    }
    size_t write(const void* buf, size_t size) override {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (m_errno) return 0;
        const bool contiguous = m_buffer.empty() || m_buffer_start + int64_t(m_buffer.size()) == m_pos;
        if (!contiguous || m_buffer.size() + size > kBufferSize) flush_locked();
        if (m_errno) return 0;
        if (size >= kBufferSize) {
            if (!pwrite_all(buf, size, m_pos)) return 0;
        } else {
            if (m_buffer.empty()) m_buffer_start = m_pos;
            const char* c = static_cast<const char*>(buf);
            m_buffer.insert(m_buffer.end(), c, c + size);
        }
        m_pos += int64_t(size);
        m_size = std::max(m_size, m_pos);
        return size;
    }
    size_t pwrite(const void* buf, size_t size, int64_t offset) override {
        std::lock_guard<std::mutex> lock(m_mutex);
        flush_locked();
        if (m_errno || !pwrite_all(buf, size, offset)) return 0;
        m_size = std::max(m_size, offset + int64_t(size));
        return size;
    }
    size_t read(void* buf, size_t size) override {
        const size_t n = pread(buf, size, m_pos);
        m_pos += int64_t(n);
        return n;
    }
    size_t pread(void* buf, size_t size, int64_t offset) override {
        std::lock_guard<std::mutex> lock(m_mutex);
        flush_locked();
        if (m_errno) return 0;
        size_t got = 0;
        while (got < size) {
            const ssize_t n = ::pread(m_out.fd(), static_cast<char*>(buf) + got, size - got, offset + int64_t(got));
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            got += size_t(n);
        }
        return got;
    }
    size_t size() const override { return size_t(m_size); }
    void flush() const override { const_cast<CheckedFileProxy*>(this)->flush_buffer(); }

    /// Writes what is buffered; returns 0 or the errno of the first failed write.
    int finish() {
        flush_buffer();
        return m_errno;
    }

private:
    static constexpr size_t kBufferSize = 1 << 20;

    void flush_buffer() {
        std::lock_guard<std::mutex> lock(m_mutex);
        flush_locked();
    }
    void flush_locked() {
        if (m_buffer.empty() || m_errno) {
            m_buffer.clear();
            return;
        }
        pwrite_all(m_buffer.data(), m_buffer.size(), m_buffer_start);
        m_buffer.clear();
    }
    bool pwrite_all(const void* buf, size_t size, int64_t offset) {
        const char* p = static_cast<const char*>(buf);
        while (size > 0) {
            const ssize_t n = ::pwrite(m_out.fd(), p, size, offset);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) {
                m_errno = n < 0 ? errno : ENOSPC;
                error(std::strerror(m_errno));
                return false;
            }
            p += n;
            size -= size_t(n);
            offset += n;
        }
        return true;
    }

    AtomicOutput& m_out;
    std::vector<char> m_buffer;
    int64_t m_buffer_start = 0;
    int64_t m_size = 0;
    int m_errno = 0;
    std::mutex m_mutex;
};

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
    // Only writers that write through an IOProxy: relief hands them one whose every write is
    // checked (see CheckedFileProxy); the others write through stdio, whose last buffered
    // bytes fail silently at fclose on a full disk.
    return out != nullptr && out->supports("ioproxy") && std::string(out->format_name()) != "null";
}

bool can_write_mipmaps(const std::string& path) {
    auto out = OIIO::ImageOutput::create(path);
    // TIFF keeps MIP levels as subimages (what maketx writes and OpenImageIO reads as levels).
    return out && out->supports("tiles") && (out->supports("mipmap") || out->supports("multiimage"));
}

namespace {

// Sample bits per pixel and the format's best compression ratio: what the smallest file that
// can hold this header's pixels is. A header that claims more than its file could possibly
// decode to is refused before anything is allocated for it.
struct PixelDataBound {
    double raw_bytes = 0;   ///< decoded pixel data the header claims, as the file stores it
    double max_ratio = 1;   ///< raw_bytes / compressed bytes can never exceed this
    std::string codec;      ///< for the message
};

// A PNG's own IHDR (OpenImageIO expands palettes and low bit depths, so its spec overstates
// what the file stores): bytes 16..25 after the 8-byte signature and the chunk header.
bool png_header(const std::string& path, uint32_t& w, uint32_t& h, int& bit_depth, int& channels) {
    unsigned char b[26] = {};
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    const std::size_t n = std::fread(b, 1, sizeof b, f);
    std::fclose(f);
    if (n != sizeof b || std::memcmp(b + 12, "IHDR", 4) != 0) return false;
    w = (uint32_t(b[16]) << 24) | (uint32_t(b[17]) << 16) | (uint32_t(b[18]) << 8) | b[19];
    h = (uint32_t(b[20]) << 24) | (uint32_t(b[21]) << 16) | (uint32_t(b[22]) << 8) | b[23];
    bit_depth = b[24];
    switch (b[25]) {  // colour type
        case 0: channels = 1; break;  // grey
        case 2: channels = 3; break;  // RGB
        case 3: channels = 1; break;  // palette index
        case 4: channels = 2; break;  // grey + alpha
        case 6: channels = 4; break;  // RGBA
        default: return false;
    }
    return true;
}

// Walks a PNG's chunks (length, type, data, CRC) without reading their data: a chunk that
// claims more bytes than the file has left is refused here, before libpng allocates for it (a
// tEXt chunk claiming 2 GB made OpenImageIO's open() allocate 2 GB). Returns "" or the problem.
std::string png_chunk_problem(const std::string& path, uintmax_t file_size) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return "";
    std::string problem;
    uint64_t pos = 8;
    unsigned char h[8];
    while (pos + 12 <= file_size) {
        if (std::fseek(f, long(pos), SEEK_SET) != 0 || std::fread(h, 1, 8, f) != 8) break;
        const uint64_t len = (uint64_t(h[0]) << 24) | (uint64_t(h[1]) << 16) | (uint64_t(h[2]) << 8) | h[3];
        if (len > 0x7fffffffu || pos + 12 + len > file_size) {
            problem = fmt::format("PNG chunk '{}' at byte {} claims {} bytes, but the file has only {} left",
                                  std::string(reinterpret_cast<const char*>(h + 4), 4), pos, len,
                                  file_size - std::min<uint64_t>(file_size, pos + 12));
            break;
        }
        if (std::memcmp(h + 4, "IEND", 4) == 0) break;
        pos += 12 + len;
    }
    std::fclose(f);
    return problem;
}

PixelDataBound pixel_data_bound(const std::string& path, const std::string& format, const OIIO::ImageSpec& spec) {
    PixelDataBound b;
    const double w = spec.width, h = spec.height;
    int bits = spec.get_int_attribute("oiio:BitsPerSample", int(spec.format.size() * 8));
    int channels = spec.nchannels;
    std::string compression = spec.get_string_attribute("compression");
    std::transform(compression.begin(), compression.end(), compression.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (format == "png") {
        uint32_t pw = 0, ph = 0;
        int depth = 8, ch = channels;
        if (png_header(path, pw, ph, depth, ch)) {
            // One filter byte per row; deflate codes at best 258 bytes in 2 bits (1032:1).
            b.raw_bytes = double(ph) * (1.0 + std::ceil(double(pw) * ch * depth / 8.0));
            b.max_ratio = 1032;
            b.codec = "deflate";
            return b;
        }
        b.max_ratio = 1032;
        b.codec = "deflate";
    } else if (format == "tiff") {
        if (spec.get_int_attribute("tiff:PhotometricInterpretation", -1) == 3) channels = 1;  // palette indices
        b.codec = compression.empty() ? "none" : compression;
        if (b.codec == "none") b.max_ratio = 1;
        else if (b.codec == "packbits") b.max_ratio = 64;      // 128 equal bytes in 2
        else if (b.codec == "lzw") b.max_ratio = 4096.0 / 1.5; // a 12-bit code stands for at most 4096 bytes
        else if (b.codec == "zip" || b.codec == "deflate" || b.codec == "adobe_deflate") b.max_ratio = 1032;
        else b.max_ratio = 1 << 17;  // zstd, lzma, jpeg, ccitt, ...: generous
    } else if (format == "openexr") {
        // EXR channels may differ in type; use each channel's own size.
        double bytes_per_pixel = 0;
        for (int c = 0; c < spec.nchannels; ++c) bytes_per_pixel += spec.channelformat(c).size();
        b.raw_bytes = w * h * bytes_per_pixel;
        b.codec = compression.empty() ? "none" : compression;
        if (b.codec == "none") b.max_ratio = 1;
        else if (b.codec == "rle") b.max_ratio = 64;
        else if (b.codec == "zip" || b.codec == "zips") b.max_ratio = 1032;
        else if (b.codec == "b44" || b.codec == "b44a") b.max_ratio = 16;
        else b.max_ratio = 1 << 17;  // piz, pxr24, dwaa, dwab: generous
        return b;
    } else {
        b.codec = compression.empty() ? format : compression;
        b.max_ratio = 1 << 17;
    }
    b.raw_bytes = h * std::ceil(w * channels * bits / 8.0);
    return b;
}


struct OpenedImage {
    std::unique_ptr<OIIO::ImageInput> in;
    OIIO::ImageSpec spec;
    std::string format;
};

// Opens an image and checks its header against the limits and its file's size; nothing of
// the pixels is allocated yet. Every refusal is an input error naming the file.
OpenedImage open_checked(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
    if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a directory, not an image");
    const auto file_size = std::filesystem::file_size(path, ec);
    if (ec) throw Error(path + ": cannot read: " + ec.message());
    if (file_size == 0) throw Error(path + ": the file is empty (0 bytes)");
    {
        unsigned char sig[8] = {};
        if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
            const std::size_t n = std::fread(sig, 1, 8, f);
            std::fclose(f);
            if (n == 8 && std::memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0) {
                const std::string problem = png_chunk_problem(path, file_size);
                if (!problem.empty()) throw Error(path + ": " + problem + ": the file is truncated or corrupt");
            }
        }
    }
    // Data maps use all four channels of a PNG for data (the cosine map): read alpha as
    // stored, not premultiplied into the colour channels.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    OpenedImage o;
    o.in = OIIO::ImageInput::open(path, &config);
    if (!o.in) {
        std::string msg = OIIO::geterror();
        if (msg.empty()) msg = "not an image OpenImageIO can read";
        throw Error(path + ": cannot read image: " + msg);
    }
    o.spec = o.in->spec();
    o.format = o.in->format_name();
    const OIIO::ImageSpec& spec = o.spec;
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        throw Error(fmt::format("{}: image is empty ({}x{}, {} channels)", path, spec.width,
                                spec.height, spec.nchannels));
    if (spec.width > kMaxImageSide || spec.height > kMaxImageSide ||
        static_cast<long long>(spec.width) * spec.height > kMaxImagePixels)
        throw Error(fmt::format("{}: image size {}x{} exceeds the limit ({} per side, {} pixels)",
                                path, spec.width, spec.height, kMaxImageSide, kMaxImagePixels));
    if (spec.nchannels > kMaxImageChannels)
        throw Error(fmt::format("{}: {} channels is more than relief reads ({})", path, spec.nchannels,
                                kMaxImageChannels));
    if (spec.deep) throw Error(path + ": deep images are not supported");
    const PixelDataBound bound = pixel_data_bound(path, o.format, spec);
    if (bound.raw_bytes > bound.max_ratio * double(file_size) + 4096.0)
        throw Error(fmt::format("{}: the header claims {}x{} with {} channels ({:.0f} bytes of pixel data), but the file "
                                "has only {} bytes, fewer than {} compression ({}) could hold: the file is truncated "
                                "or its header is wrong",
                                path, spec.width, spec.height, spec.nchannels, bound.raw_bytes, file_size,
                                bound.codec, bound.max_ratio == 1 ? std::string("no compression: 1:1")
                                                                  : fmt::format("at best {:.0f}:1", bound.max_ratio)));
    return o;
}

}  // namespace

ImageHeader read_image_header(const std::string& path) {
    const OpenedImage o = open_checked(path);
    return {o.spec.width, o.spec.height, o.spec.nchannels, int(o.spec.format.size())};
}

Image read_image(const std::string& path) {
    OpenedImage o = open_checked(path);
    const OIIO::ImageSpec& spec = o.spec;
    const std::string& format = o.format;
    auto& in = o.in;
    check_memory_budget(add_sat(kProcessBaselineBytes,
                                estimate_image_read_bytes(spec.width, spec.height, spec.nchannels,
                                                          int64_t(spec.format.size()))),
                        fmt::format("reading {} ({}x{}, {} channels)", path, spec.width, spec.height, spec.nchannels));

    Image img(spec.width, spec.height, spec.nchannels);
    const bool ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data());
    // A reader may return true and still have reported a failed or partial read (a TIFF cut
    // short decodes its missing strips as zeros with an error recorded): any error counts.
    if (!ok || in->has_error()) {
        std::string msg = in->geterror();
        if (msg.empty()) msg = "OpenImageIO reported no reason";
        throw Error(path + ": cannot read pixels (truncated or corrupt?): " + msg);
    }
    for (const auto& p : spec.extra_attribs) {
        const std::string name = p.name().string();
        if (name.rfind("relief:", 0) == 0) img.attributes[name] = p.get_string();
    }
    decode_relief_description(spec.get_string_attribute("ImageDescription"), img);
    img.attributes["file:format"] = format;
    img.attributes["file:pixel_type"] = spec.format.c_str();
    if (!in->close() || in->has_error()) throw Error(path + ": cannot read image: " + in->geterror());
    return img;
}

namespace {

// Reads every level of a file back whole: a write that fell short (a full disk) leaves tiles
// that do not decode, or fewer levels.
void verify_levels(const std::string& path, const std::string& written, std::size_t expected) {
    auto in = OIIO::ImageInput::open(written);
    if (!in) throw Error(path + ": cannot read back what was written: " + OIIO::geterror(), ErrorKind::Output);
    std::vector<float> buffer;
    std::size_t n = 0;
    // OpenImageIO reads a texture TIFF's subimages as the MIP levels of its first.
    for (; n < expected && in->seek_subimage(0, int(n)); ++n) {
        const OIIO::ImageSpec& spec = in->spec();
        buffer.resize(std::size_t(spec.width) * spec.height * spec.nchannels);
        if (!in->read_image(0, int(n), 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buffer.data()) || in->has_error())
            throw Error(fmt::format("{}: level {} does not read back: {}", path, n, in->geterror()), ErrorKind::Output);
    }
    if (n != expected)
        throw Error(fmt::format("{}: {} of {} levels read back", path, n, expected), ErrorKind::Output);
}

}  // namespace

void write_image(const std::string& path, const Image& image, const ImageWriteOptions& options) {
    if (image.empty()) throw Error(path + ": refusing to write an empty image", ErrorKind::Internal);
    auto out = OIIO::ImageOutput::create(path);
    if (!out || !can_write_image_format(path))
        throw Error(path + ": no image format relief writes has this extension (.png, .exr, .tif, .jpg, ...)",
                    ErrorKind::Output);
    AtomicOutput target(path);

    const PixelType type = options.pixel_type.value_or(default_pixel_type(path));
    check_pixel_type(path, type);
    // 8- and 16-bit PNG of data (linear or untagged): relief's own encoder, which deflates
    // on all cores (core/png_write.h); the same chunks OpenImageIO would write. Typed
    // metadata carried over from another file (relief convert) goes through OpenImageIO.
    if (format_of(path) == "png" && image.channels <= 4 && !options.png_via_oiio && options.metadata.empty() &&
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
        const int bits = type == PixelType::UInt8 ? 8 : 16;
        const bool rectangular = options.dither_noise == ImageWriteOptions::DitherNoise::Rectangular;
        write_png(target, image.width, image.height, image.channels, bits,
                  PngRowSource([&](int y, uint8_t* row) {
                      quantize_png_row(image, y, bits, options.dither, rectangular, row);
                  }),
                  text, options.color_space == "Linear", enc);
        target.commit();
        return;
    }
    CheckedFileProxy proxy(target);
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
    // TIFF MIP levels are subimages, and OpenImageIO 2.4's TIFF writer appends a subimage by
    // closing the file and opening it again in libtiff's append mode. Through an IOProxy that
    // finds no header and starts the file over (only the last level was left: strace shows the
    // header rewritten at each level, never read), and so does it without the (empty) Exif
    // directory that tiff:write_exif 0 drops. Those files are written by name, with the Exif
    // directory (whose write the writer reports as failed while it succeeds), and read back
    // whole before the rename (verify_levels), which catches what the proxy would: a short
    // write leaves tiles that do not decode.
    const bool subimage_levels = options.mip_levels && !options.mip_levels->empty() && !out->supports("mipmap");
    // OIIO 2.4's TIFF writer fails writing an empty Exif directory at close (and records it
    // as an error while returning true); relief stores no Exif data.
    if (!subimage_levels) spec.attribute("tiff:write_exif", 0);
    OIIO::Filesystem::IOProxy* io = &proxy;
    if (!subimage_levels) spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &io);

    // Every step: its return value, the writer's error string, and the proxy's errno.
    auto check = [&](bool ok, const std::string& step) {
        const int err = proxy.finish();
        if (err) target.fail(step + " failed", err);
        if (!ok || out->has_error()) {
            std::string msg = out->geterror();
            // With subimages the TIFF writer needs its (empty) Exif directory to append the next
            // one (without it, the file starts over); writing it is reported as failed while
            // it succeeds. The file is read back whole at the end instead.
            if (ok && subimage_levels && msg.find("of the Exif data") != std::string::npos) return;
            if (msg.empty()) msg = "OpenImageIO reported no reason";
            throw Error(path + ": " + step + " failed: " + msg, ErrorKind::Output);
        }
    };

    // ---- tiled, MIP-mapped output (relief convert --mipmap) ------------------------------
    const std::vector<Image> no_levels;
    const std::vector<Image>& levels = options.mip_levels ? *options.mip_levels : no_levels;
    check_texture_layout(path, *out, image, options, levels);
    spec.tile_width = options.tile_width;
    spec.tile_height = options.tile_height;
    // --------------------------------------------------------------------------------------

    check(out->open(target.temp_path(), spec), "open for writing");
    for (std::size_t level = 0; level <= levels.size(); ++level) {
        const Image& img = level == 0 ? image : levels[level - 1];
        if (level > 0) {  // the next MIP level, in the same file
            OIIO::ImageSpec ls = spec;
            ls.width = ls.full_width = img.width;
            ls.height = ls.full_height = img.height;
            // OpenEXR has MIP levels; TIFF stores them as further subimages, as maketx does.
            const auto mode = out->supports("mipmap") ? OIIO::ImageOutput::AppendMIPLevel
                                                      : OIIO::ImageOutput::AppendSubimage;
            check(out->open(target.temp_path(), ls, mode), fmt::format("adding MIP level {}", level));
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
        check(ok, level == 0 ? std::string("write") : fmt::format("write of MIP level {}", level));
    }
    check(out->close(), "close");
    out.reset();  // the writer lets go of the proxy
    if (const int err = proxy.finish()) target.fail("close failed", err);
    if (subimage_levels) verify_levels(path, target.temp_path(), levels.size() + 1);
    target.commit();
}

}  // namespace relief
