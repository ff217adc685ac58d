#include <fmt/format.h>  // before any OpenImageIO header (debian-deps.md, trap D)

#include "core/image_metadata.h"

#include "core/error.h"
#include "core/image.h"
#include "core/image_io.h"
#include "core/image_metadata_oiio.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

namespace relief {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

MetadataItem from_param(const OIIO::ParamValue& p) {
    MetadataItem m;
    m.name = p.name().string();
    m.type = p.type().c_str();
    if (p.type().basetype == OIIO::TypeDesc::STRING) {
        for (int i = 0; i < p.nvalues() * std::max(1, p.type().arraylen); ++i)
            m.strings.push_back(p.get_ustring_indexed(i).string());
    } else {
        const auto* b = static_cast<const unsigned char*>(p.data());
        m.bytes.assign(b, b + p.datasize());
    }
    return m;
}

// A PNG's colour chunks before its image data: sRGB, gAMA and iCCP (PNG 1.2, section 4.2.2).
std::optional<std::string> png_colour_chunk(const std::string& path) {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
    if (!f) return std::nullopt;
    unsigned char sig[8];
    if (std::fread(sig, 1, 8, f.get()) != 8 || std::memcmp(sig, "\x89PNG\r\n\x1a\n", 8) != 0) return std::nullopt;
    // The colour chunks precede the image data; the most specific one names the tag.
    std::optional<std::string> srgb, icc, gamma;
    for (int guard = 0; guard < 10000; ++guard) {
        unsigned char head[8];
        if (std::fread(head, 1, 8, f.get()) != 8) break;
        const uint32_t len = (uint32_t(head[0]) << 24) | (uint32_t(head[1]) << 16) | (uint32_t(head[2]) << 8) | head[3];
        const std::string type(reinterpret_cast<const char*>(head + 4), 4);
        if (type == "IDAT" || type == "IEND" || len > (1u << 31)) break;
        long skip = long(len) + 4;  // the data and its CRC
        if (type == "sRGB") {
            srgb = "a PNG sRGB chunk";
        } else if (type == "gAMA" && len == 4) {
            unsigned char g[4];
            if (std::fread(g, 1, 4, f.get()) != 4) break;
            skip -= 4;
            const uint32_t v = (uint32_t(g[0]) << 24) | (uint32_t(g[1]) << 16) | (uint32_t(g[2]) << 8) | g[3];
            // gAMA holds 100000 / display gamma; 100000 is linear.
            if (v != 100000 && v != 0) gamma = fmt::format("a PNG gAMA chunk (gamma {:.3g})", 100000.0 / double(v));
        } else if (type == "iCCP") {
            std::string name;
            for (uint32_t i = 0; i < std::min<uint32_t>(len, 80); ++i) {
                const int c = std::fgetc(f.get());
                --skip;
                if (c <= 0) break;
                name += static_cast<char>(c);
            }
            icc = fmt::format("a PNG iCCP chunk (ICC profile '{}')", name);
        }
        if (std::fseek(f.get(), skip, SEEK_CUR) != 0) break;
    }
    if (srgb) return srgb;
    if (icc) return icc;
    return gamma;
}

bool nonlinear_space_name(const std::string& name) {
    const std::string n = lower(name);
    if (n.empty() || n.find("lin") != std::string::npos || n.find("raw") != std::string::npos ||
        n.find("data") != std::string::npos)
        return false;
    for (const char* k : {"srgb", "gamma", "rec709", "rec.709", "display", "g2.2", "g22", "g2.4", "g24", "bt1886",
                          "bt.1886", "adobe"})
        if (n.find(k) != std::string::npos) return true;
    return false;
}

const MetadataItem* find_item(const ImageFileInfo& info, const std::string& name) {
    for (const MetadataItem& m : info.metadata)
        if (m.name == name) return &m;
    return nullptr;
}

int item_int(const MetadataItem& m) {
    int v = 0;
    if (m.type == "int" && m.bytes.size() >= sizeof v) std::memcpy(&v, m.bytes.data(), sizeof v);
    return v;
}

}  // namespace

MetadataItem MetadataItem::text(std::string name, std::string value) {
    MetadataItem m;
    m.name = std::move(name);
    m.type = "string";
    m.strings.push_back(std::move(value));
    return m;
}

MetadataItem MetadataItem::number(std::string name, float value) {
    MetadataItem m;
    m.name = std::move(name);
    m.type = "float";
    m.bytes.resize(sizeof value);
    std::memcpy(m.bytes.data(), &value, sizeof value);
    return m;
}

MetadataItem MetadataItem::integer(std::string name, int value) {
    MetadataItem m;
    m.name = std::move(name);
    m.type = "int";
    m.bytes.resize(sizeof value);
    std::memcpy(m.bytes.data(), &value, sizeof value);
    return m;
}

ImageFileInfo read_image_file_info(const std::string& path) {
    // read_image's checks of the file and its header first (missing, empty, sizes beyond the
    // limits, a header claiming more than the file holds, PNG chunks longer than the file,
    // which would make OpenImageIO's open allocate what they claim).
    (void)read_image_header(path);
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        std::string msg = OIIO::geterror();
        if (msg.empty()) msg = "not an image OpenImageIO can read";
        throw Error(path + ": cannot read image: " + msg);
    }
    ImageFileInfo info;
    info.path = path;
    info.format = in->format_name();
    const OIIO::ImageSpec& spec = in->spec();
    info.pixel_type = spec.format.c_str();
    info.width = spec.width;
    info.height = spec.height;
    info.channels = spec.nchannels;
    info.channel_names = spec.channelnames;
    info.tiled = spec.tile_width > 0;
    int levels = 1;
    while (levels < 64 && in->seek_subimage(0, levels)) ++levels;
    info.mip_levels = levels;
    for (const OIIO::ParamValue& p : spec.extra_attribs) info.metadata.push_back(from_param(p));
    Image relief;
    for (const MetadataItem& m : info.metadata)
        if (starts_with(m.name, "relief:") && !m.strings.empty()) relief.attributes[m.name] = m.strings.front();
    decode_relief_description(spec.get_string_attribute("ImageDescription"), relief);
    info.relief = std::move(relief.attributes);
    in->close();
    (void)OIIO::geterror();  // seek_subimage past the last level records an error
    return info;
}

Image read_image_level(const std::string& path, int level) {
    const ImageFileInfo info = read_image_file_info(path);  // the missing-file and format errors
    if (level < 0 || level >= info.mip_levels)
        throw Error(fmt::format("{}: has {} MIP level(s); there is no level {}", path, info.mip_levels, level));
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in || !in->seek_subimage(0, level)) throw Error(path + ": cannot read image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    if (static_cast<long long>(spec.width) * spec.height > kMaxImagePixels)
        throw Error(fmt::format("{}: MIP level {} is {}x{}, larger than relief reads", path, level, spec.width,
                                spec.height));
    Image img(spec.width, spec.height, spec.nchannels);
    if (!in->read_image(0, level, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
        throw Error(fmt::format("{}: cannot read MIP level {}: {}", path, level, in->geterror()));
    in->close();
    return img;
}

std::vector<MetadataItem> carried_metadata(const ImageFileInfo& info, bool colour_changed) {
    static const std::array<const char*, 18> kDropped{
        "compression", "planarconfig", "textureformat", "wrapmodes", "fovcot", "worldtocamera", "worldtoscreen",
        "Software", "DateTime", "ImageDescription", "ICCProfile", "Exif:ColorSpace", "Exif:PixelXDimension",
        "Exif:PixelYDimension", "XMP:PixelXDimension", "XMP:PixelYDimension", "smpte:TimeCode", "Orientation"};
    std::vector<MetadataItem> out;
    for (const MetadataItem& m : info.metadata) {
        const std::string& n = m.name;
        if (starts_with(n, "oiio:") || starts_with(n, "relief:") || starts_with(n, "file:") ||
            starts_with(n, "png:") || starts_with(n, "tiff:") || starts_with(n, "jpeg:") ||
            starts_with(n, "openexr:") || starts_with(n, "thumbnail_"))
            continue;
        if (std::find_if(kDropped.begin(), kDropped.end(), [&](const char* d) { return n == d; }) != kDropped.end())
            continue;
        if (colour_changed && n == "chromaticities") continue;
        out.push_back(m);
    }
    return out;
}

std::string metadata_text(const ImageFileInfo& info, const std::string& name) {
    const MetadataItem* m = find_item(info, name);
    if (!m) return "";
    if (!m->strings.empty()) return m->strings.front();
    if (m->type == "int") return std::to_string(item_int(*m));
    if (m->type == "float" && m->bytes.size() >= sizeof(float)) {
        float v = 0;
        std::memcpy(&v, m->bytes.data(), sizeof v);
        return fmt::format("{}", v);
    }
    return "";
}

std::optional<std::string> nonlinear_colour_tag(const ImageFileInfo& info) {
    if (info.format == "png") return png_colour_chunk(info.path);
    if (find_item(info, "ICCProfile")) return std::string("an embedded ICC profile");
    if (const MetadataItem* cs = find_item(info, "Exif:ColorSpace"); cs && item_int(*cs) == 1)
        return std::string("Exif:ColorSpace = 1 (sRGB)");
    if (info.format == "jpeg") return std::nullopt;  // OpenImageIO's "sRGB" for JPEG is a guess
    const std::string space = metadata_text(info, "oiio:ColorSpace");
    if (nonlinear_space_name(space)) return fmt::format("oiio:ColorSpace '{}'", space);
    return std::nullopt;
}

void add_metadata(OIIO::ImageSpec& spec, const std::vector<MetadataItem>& items) {
    for (const MetadataItem& m : items) {
        const OIIO::TypeDesc t(m.type);
        if (t.basetype == OIIO::TypeDesc::UNKNOWN) continue;
        if (t.basetype == OIIO::TypeDesc::STRING) {
            if (m.strings.empty()) continue;
            if (m.strings.size() == 1 && t.arraylen == 0) {
                spec.attribute(m.name, m.strings.front());
                continue;
            }
            std::vector<OIIO::ustring> u;
            for (const std::string& s : m.strings) u.emplace_back(s);
            spec.attribute(m.name, OIIO::TypeDesc(OIIO::TypeDesc::STRING, int(u.size())), u.data());
            continue;
        }
        const std::size_t size = t.size();
        if (size == 0 || m.bytes.empty() || m.bytes.size() % size != 0) continue;
        const int n = int(m.bytes.size() / size);
        OIIO::TypeDesc all = t;
        if (n > 1) all.arraylen = t.arraylen > 0 ? t.arraylen * n : n;  // several values: one array
        spec.attribute(m.name, all, m.bytes.data());
    }
}

}  // namespace relief
