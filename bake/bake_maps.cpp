#include <fmt/format.h>

#include "bake/bake_maps.h"

#include "bake/cosine_map.h"
#include "bake/id_colors.h"
#include "bake/normal_encoding.h"
#include "bake/normal_map_curvature.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/version.h"

#include <algorithm>
#include <array>
#include <exception>
#include <filesystem>

namespace relief {

namespace {
constexpr std::array<std::pair<BakeMap, std::string_view>, 15> kMaps{{{BakeMap::Normal, "normal"},
                                                                       {BakeMap::Object, "object"},
                                                                       {BakeMap::Polar, "polar"},
                                                                       {BakeMap::Octahedral, "octahedral"},
                                                                       {BakeMap::Cosine, "cosine"},
                                                                       {BakeMap::Height, "height"},
                                                                       {BakeMap::Mask, "mask"},
                                                                       {BakeMap::Ao, "ao"},
                                                                       {BakeMap::BentNormal, "bent-normal"},
                                                                       {BakeMap::Thickness, "thickness"},
                                                                       {BakeMap::Curvature, "curvature"},
                                                                       {BakeMap::Position, "position"},
                                                                       {BakeMap::WorldPosition, "world-position"},
                                                                       {BakeMap::WorldNormal, "world-normal"},
                                                                       {BakeMap::Ids, "ids"}}};

// A name in the ids map's metadata list: ',', ';', '=', '%' and control characters
// percent-encoded, so the list survives relief's "key=value;..." ImageDescription mirror.
std::string list_escape(const std::string& name) {
    std::string out;
    for (unsigned char c : name) {
        if (c == ',' || c == ';' || c == '=' || c == '%' || c < 0x20 || c == 0x7f) out += fmt::format("%{:02X}", c);
        else out += static_cast<char>(c);
    }
    return out;
}

std::string lower_ext(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
    return e;
}
}  // namespace

std::string_view to_string(BakeMap m) {
    for (const auto& [v, n] : kMaps)
        if (v == m) return n;
    return "?";
}
std::optional<BakeMap> parse_bake_map(std::string_view s) {
    for (const auto& [v, n] : kMaps)
        if (n == s) return v;
    return std::nullopt;
}
std::vector<BakeMap> all_bake_maps() {
    std::vector<BakeMap> v;
    for (const auto& [m, n] : kMaps) v.push_back(m);
    return v;
}
std::string bake_map_names() {
    std::string s;
    for (const auto& [m, n] : kMaps) s += (s.empty() ? "" : ", ") + std::string(n);
    return s;
}

std::vector<BakeMap> parse_bake_map_list(std::string_view list) {
    std::vector<BakeMap> out;
    std::size_t pos = 0;
    while (pos <= list.size()) {
        std::size_t end = list.find(',', pos);
        if (end == std::string_view::npos) end = list.size();
        std::string_view item = list.substr(pos, end - pos);
        while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
        while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
        if (!item.empty()) {
            const auto m = parse_bake_map(item);
            if (!m)
                throw Error(fmt::format("unknown map '{}' (known: {})", item, bake_map_names()), ErrorKind::Usage);
            if (std::find(out.begin(), out.end(), *m) == out.end()) out.push_back(*m);
        }
        pos = end + 1;
    }
    if (out.empty()) throw Error(fmt::format("--maps is empty (known: {})", bake_map_names()), ErrorKind::Usage);
    return out;
}

std::string bake_map_path(const std::string& main_path, BakeMap map) {
    if (map == BakeMap::Normal) return main_path;
    const std::filesystem::path p(main_path);
    std::string ext = p.extension().string();
    if (map == BakeMap::Height || map == BakeMap::WorldPosition) ext = ".exr";
    if (map == BakeMap::Mask) ext = ".png";
    const std::string name = p.stem().string() + "_" + std::string(to_string(map)) + ext;
    return (p.has_parent_path() ? p.parent_path() / name : std::filesystem::path(name)).string();
}

void check_maps_available(const std::vector<BakeMap>& maps, const BakeFields& f, const MapWriteOptions& o) {
    for (BakeMap m : maps) {
        const bool needs_object = m == BakeMap::Object || (m == BakeMap::Normal && o.space == NormalSpace::Object);
        if (needs_object && f.object.empty())
            throw Error(fmt::format("map '{}' needs object-space normals, which need a low poly (LOW) and a "
                                    "high poly (--high) or a height map (--height)", to_string(m)), ErrorKind::Usage);
        if (m == BakeMap::Height && f.distance.empty())
            throw Error("map 'height' needs ray distances, which only a bake from a high poly (--high) has",
                        ErrorKind::Usage);
        const bool needs_tangent = m == BakeMap::Polar || m == BakeMap::Octahedral || m == BakeMap::Cosine ||
                                   (m == BakeMap::Normal && o.space == NormalSpace::Tangent);
        if (needs_tangent && f.tangent.empty())
            throw Error(fmt::format("map '{}' needs tangent-space normals, which this bake did not compute",
                                    to_string(m)), ErrorKind::Internal);
        if (m == BakeMap::Mask && f.state.empty())
            throw Error("map 'mask' needs the low poly (LOW) or --high: it shows the low poly's UV coverage",
                        ErrorKind::Usage);
        if (m == BakeMap::WorldNormal && f.object.empty())
            throw Error("map 'world-normal' needs the high poly's normals: a ray bake from a high poly (--high)",
                        ErrorKind::Usage);
        const Image* secondary = m == BakeMap::Ao                                            ? &f.ao
                                 : m == BakeMap::BentNormal                                  ? &f.bent
                                 : m == BakeMap::Thickness                                   ? &f.thickness
                                 : m == BakeMap::Curvature                                   ? &f.curvature
                                 : m == BakeMap::Position || m == BakeMap::WorldPosition     ? &f.position
                                 : m == BakeMap::Ids                                         ? &f.ids
                                                                                             : nullptr;
        if (secondary && secondary->empty())
            throw Error(fmt::format("map '{}' is made from the high poly around each hit: it needs a ray bake "
                                    "from a high poly (--high)", to_string(m)), ErrorKind::Usage);
    }
}

int64_t pad_fields(BakeFields& f, const PaddingOptions& padding) {
    if (f.known.empty()) return 0;
    std::vector<PadTarget> targets;
    if (!f.tangent.empty()) targets.push_back({&f.tangent, 3});
    if (!f.object.empty()) targets.push_back({&f.object, 3});
    if (!f.distance.empty()) targets.push_back({&f.distance, 0});
    // Scalars and positions are averaged like the distance, bent normals renormalized like
    // normals; IDs are labels: copied from the nearest island texel, never blended.
    for (Image* img : {&f.ao, &f.thickness, &f.curvature, &f.position})
        if (!img->empty()) targets.push_back({img, 0});
    if (!f.bent.empty()) targets.push_back({&f.bent, 3});
    if (!f.ids.empty()) targets.push_back({&f.ids, 0, true});
    return pad_images(targets, f.known, padding);
}

Image build_map_image(BakeMap map, const BakeFields& f, const MapWriteOptions& o, const std::string& main_path) {
    const int W = f.width, H = f.height;
    const std::string path = bake_map_path(main_path, map);
    const bool exr = lower_ext(path) == ".exr";
    NormalMapInfo info = f.tangent_info;
    info.from_metadata = true;
    auto finish = [&](Image& img) {
        if (auto it = o.map_attributes.find(map); it != o.map_attributes.end())
            for (const auto& [k, v] : it->second) img.attributes[k] = v;
        if (!o.options_text.empty()) img.attributes[kMetaOptions] = o.options_text;
        if (!o.job_key.empty()) img.attributes[kMetaJobKey] = o.job_key;
        img.attributes[kMetaGenerator] = std::string("relief ") + version();
    };

    switch (map) {
        case BakeMap::Normal:
        case BakeMap::Object: {
            const bool object = map == BakeMap::Object || o.space == NormalSpace::Object;
            const Image& src = object ? f.object : f.tangent;
            const bool alpha = o.alpha && !f.coverage.empty();
            Image img(W, H, alpha ? 4 : 3);
            parallel_for(0, H, 16, [&](int64_t y0, int64_t y1) {
                for (int y = int(y0); y < int(y1); ++y)
                    for (int x = 0; x < W; ++x) {
                        const float* s = src.texel(x, y);
                        float* d = img.texel(x, y);
                        encode_normal(NormalEncoding::Rgb, !object, Vec3(s[0], s[1], s[2]), d);
                        if (alpha) d[3] = f.coverage.at(x, y);
                    }
            }, o.nthreads);
            info.space = object ? NormalSpace::Object : NormalSpace::Tangent;
            info.encoding = NormalEncoding::Rgb;
            set_normal_map_info(img, info);
            finish(img);
            return img;
        }
        case BakeMap::Polar:
        case BakeMap::Octahedral: {
            const NormalEncoding enc = map == BakeMap::Polar ? NormalEncoding::Polar : NormalEncoding::Octahedral;
            // Two channels only in EXR; elsewhere a zero third channel keeps readers from taking
            // the second channel for alpha (PNG has no two-channel colour type).
            const int nc = exr ? 2 : 3;
            Image img(W, H, nc);
            parallel_for(0, H, 16, [&](int64_t y0, int64_t y1) {
                float tmp[3];
                for (int y = int(y0); y < int(y1); ++y)
                    for (int x = 0; x < W; ++x) {
                        const float* s = f.tangent.texel(x, y);
                        encode_normal(enc, true, Vec3(s[0], s[1], s[2]), tmp);
                        float* d = img.texel(x, y);
                        d[0] = tmp[0];
                        d[1] = tmp[1];
                        if (nc == 3) d[2] = 0.0f;
                    }
            }, o.nthreads);
            info.space = NormalSpace::Tangent;
            info.encoding = enc;
            set_normal_map_info(img, info);
            finish(img);
            return img;
        }
        case BakeMap::Cosine: {
            // The cosine map is defined on OpenGL-green normals.
            const Image* src = &f.tangent;
            Image gl;
            if (f.tangent_info.green == GreenConvention::DirectX) {
                gl = f.tangent;
                for (std::size_t i = 0; i < gl.pixels.size(); i += 3) gl.pixels[i + 1] = -gl.pixels[i + 1];
                src = &gl;
            }
            Image img = make_cosine_map(*src, nullptr, o.nthreads);
            // (insert_or_assign: GCC 12 warns falsely (-Wrestrict) on operator[] = here)
            img.attributes.insert_or_assign(kMetaFrame, std::string(to_string(f.tangent_info.frame)));
            finish(img);
            return img;
        }
        case BakeMap::Height: {
            Image img = f.distance;
            img.attributes[kMetaKind] = "height";
            img.attributes["relief:units"] = "world";
            finish(img);
            return img;
        }
        case BakeMap::Mask: {
            Image img(W, H, 1);
            for (std::size_t i = 0; i < f.state.size(); ++i)
                img.pixels[i] = f.state[i] == 2 ? 1.0f : f.state[i] == 1 ? 128.0f / 255.0f : 0.0f;
            img.attributes[kMetaKind] = "mask";
            img.attributes["relief:layout"] = "255 baked, 128 covered but missed, 0 outside";
            finish(img);
            return img;
        }
        case BakeMap::Ao:
        case BakeMap::Thickness: {
            Image img = map == BakeMap::Ao ? f.ao : f.thickness;
            for (float& v : img.pixels) v = std::clamp(v, 0.0f, 1.0f);
            img.attributes[kMetaKind] = map == BakeMap::Ao ? "ao" : "thickness";
            img.attributes["relief:layout"] = map == BakeMap::Ao ? "1 = unoccluded, 0 = fully occluded, linear"
                                                                 : "1 = as deep as the distance or more, 0 = thin";
            finish(img);
            return img;
        }
        case BakeMap::BentNormal: {
            Image img(W, H, 3);
            parallel_for(0, H, 16, [&](int64_t y0, int64_t y1) {
                for (int y = int(y0); y < int(y1); ++y)
                    for (int x = 0; x < W; ++x) {
                        const float* b = f.bent.texel(x, y);
                        encode_normal(NormalEncoding::Rgb, true, Vec3(b[0], b[1], b[2]), img.texel(x, y));
                    }
            }, o.nthreads);
            info.space = NormalSpace::Tangent;
            info.encoding = NormalEncoding::Rgb;
            set_normal_map_info(img, info);
            img.attributes[kMetaKind] = "bent-normal";
            finish(img);
            return img;
        }
        case BakeMap::Curvature: {
            if (!(o.curvature_scale > 0.0) || !std::isfinite(o.curvature_scale))
                throw Error(fmt::format("curvature scale {} must be a positive number", o.curvature_scale),
                            ErrorKind::Usage);
            Image img(W, H, 1);
            for (std::size_t i = 0; i < img.pixels.size(); ++i)
                img.pixels[i] = encode_curvature(f.curvature.pixels[i], o.curvature_scale);
            img.attributes[kMetaKind] = "curvature";
            img.attributes["relief:layout"] = "0.5 + 0.5 clamp(mean curvature x scale, -1, 1): 1 convex, 0 concave";
            img.attributes["relief:curvature-scale"] = fmt::format("{:.9g}", o.curvature_scale);
            img.attributes["relief:curvature-units"] = "world";
            finish(img);
            return img;
        }
        case BakeMap::Position: {
            Image img(W, H, 3);
            const Bounds3& b = f.high_bounds;
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    const float* p = f.position.texel(x, y);
                    float* d = img.texel(x, y);
                    for (int c = 0; c < 3; ++c) {
                        const double ext = double(b.hi[c]) - b.lo[c];
                        d[c] = ext > 0.0 ? static_cast<float>(std::clamp((p[c] - double(b.lo[c])) / ext, 0.0, 1.0))
                                         : 0.5f;
                    }
                }
            img.attributes[kMetaKind] = "position";
            img.attributes["relief:layout"] = "(p - bounds-min) / (bounds-max - bounds-min) per axis";
            img.attributes["relief:bounds-min"] = fmt::format("{:.9g},{:.9g},{:.9g}", b.lo.x, b.lo.y, b.lo.z);
            img.attributes["relief:bounds-max"] = fmt::format("{:.9g},{:.9g},{:.9g}", b.hi.x, b.hi.y, b.hi.z);
            finish(img);
            return img;
        }
        case BakeMap::WorldPosition: {
            Image img = f.position;
            img.attributes[kMetaKind] = "world-position";
            img.attributes["relief:units"] = "world";
            finish(img);
            return img;
        }
        case BakeMap::WorldNormal: {
            Image img(W, H, 3);
            parallel_for(0, H, 16, [&](int64_t y0, int64_t y1) {
                for (int y = int(y0); y < int(y1); ++y)
                    for (int x = 0; x < W; ++x) {
                        const float* n = f.object.texel(x, y);
                        encode_normal(NormalEncoding::Rgb, false, Vec3(n[0], n[1], n[2]), img.texel(x, y));
                    }
            }, o.nthreads);
            info.space = NormalSpace::Object;
            info.encoding = NormalEncoding::Rgb;
            set_normal_map_info(img, info);
            img.attributes["relief:map"] = "world-normal";
            finish(img);
            return img;
        }
        case BakeMap::Ids: {
            // One colour per ID, computed once.
            std::vector<std::array<float, 3>> colours;
            std::string listing;
            for (const std::string& name : f.id_names) {
                colours.push_back(id_color(name));
                listing += (listing.empty() ? "" : ",") + list_escape(name) + "=" + id_color_hex(name).data();
            }
            if (colours.empty()) colours.push_back(id_color(""));
            Image img(W, H, 3);
            for (std::size_t i = 0; i < std::size_t(W) * H; ++i) {
                const float v = f.ids.pixels[i];
                const std::size_t id = v >= 0.0f && v < float(colours.size()) ? std::size_t(v) : 0;
                for (int c = 0; c < 3; ++c) img.pixels[3 * i + c] = colours[id][c];
            }
            img.attributes[kMetaKind] = "ids";
            img.attributes["relief:ids"] = listing;
            finish(img);
            return img;
        }
    }
    throw Error("build_map_image: unknown map", ErrorKind::Internal);
}

std::vector<std::string> write_bake_maps(const std::vector<BakeMap>& maps, const BakeFields& fields,
                                         const std::string& main_path, const MapWriteOptions& o) {
    check_maps_available(maps, fields, o);
    std::vector<std::string> written(maps.size());
    // Files are independent: encode and write them in parallel (zlib is single-threaded per
    // file). Each write is atomic; the first error is rethrown after all have finished.
    std::vector<std::exception_ptr> errors(maps.size());
    parallel_for(0, static_cast<int64_t>(maps.size()), 1, [&](int64_t b, int64_t e) {
        for (int64_t i = b; i < e; ++i) {
            try {
                const BakeMap m = maps[i];
                const std::string path = bake_map_path(main_path, m);
                const Image img = build_map_image(m, fields, o, main_path);
                ImageWriteOptions w;
                w.pixel_type = o.pixel_type.value_or(default_pixel_type(path));
                if (m == BakeMap::Height || m == BakeMap::WorldPosition) w.pixel_type = PixelType::Float;
                if (m == BakeMap::Mask) w.pixel_type = PixelType::UInt8;
                w.dither = o.dither && m != BakeMap::Mask;
                w.color_space = "Linear";
                // --png-compression / --png-filter (default level 2, "up": as fast as level 1,
                // 5.5 % above level 6 with adaptive filters at a fifth of its time;
                // docs/bake.md, "Writing PNG").
                w.png_compression = o.png_compression;
                w.png_filter = o.png_filter;
                write_image(path, img, w);
                written[i] = path;
            } catch (...) {
                errors[i] = std::current_exception();
            }
        }
    }, o.nthreads);
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
    return written;
}

BakeFields fields_from(BakeResult& r, const BakeSettings& s) {
    BakeFields f;
    f.width = s.width;
    f.height = s.height;
    f.tangent = std::move(r.tangent);
    f.object = std::move(r.object);
    f.coverage = std::move(r.coverage);
    f.distance = std::move(r.distance);
    f.ao = std::move(r.ao);
    f.bent = std::move(r.bent);
    f.thickness = std::move(r.thickness);
    f.curvature = std::move(r.curvature);
    f.position = std::move(r.position);
    f.ids = std::move(r.ids);
    f.known.resize(r.texel_state.size());
    f.state.resize(r.texel_state.size());
    for (std::size_t i = 0; i < r.texel_state.size(); ++i) {
        f.state[i] = static_cast<uint8_t>(r.texel_state[i]);
        f.known[i] = r.texel_state[i] == TexelState::Baked;
    }
    f.tangent_info.frame = s.frame;
    f.tangent_info.green = s.green;
    return f;
}

}  // namespace relief
