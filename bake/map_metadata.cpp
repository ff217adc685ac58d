#include "bake/map_metadata.h"

#include "core/name_table.h"
#include "core/error.h"
#include "core/version.h"
#include "mesh/assets.h"

#include <charconv>
#include <cmath>

#include <array>
#include <utility>

namespace relief {
namespace {


constexpr std::array<std::pair<TangentFrame, std::string_view>, 2> kFrames{
    {{TangentFrame::MikkTSpace, "mikktspace"}, {TangentFrame::NormalOnly, "normal-only"}}};
constexpr std::array<std::pair<NormalSpace, std::string_view>, 2> kSpaces{
    {{NormalSpace::Tangent, "tangent"}, {NormalSpace::Object, "object"}}};
constexpr std::array<std::pair<GreenConvention, std::string_view>, 2> kGreens{
    {{GreenConvention::OpenGL, "gl"}, {GreenConvention::DirectX, "dx"}}};
constexpr std::array<std::pair<NormalEncoding, std::string_view>, 3> kEncodings{
    {{NormalEncoding::Rgb, "rgb"}, {NormalEncoding::Polar, "polar"}, {NormalEncoding::Octahedral, "octahedral"}}};

}  // namespace

std::string_view to_string(TangentFrame v) { return name_in(kFrames, v); }
std::string_view to_string(NormalSpace v) { return name_in(kSpaces, v); }
std::string_view to_string(GreenConvention v) { return name_in(kGreens, v); }
std::string_view to_string(NormalEncoding v) { return name_in(kEncodings, v); }
std::optional<TangentFrame> parse_tangent_frame(std::string_view s) { return parse_in(kFrames, s); }
std::optional<NormalSpace> parse_normal_space(std::string_view s) { return parse_in(kSpaces, s); }
std::optional<GreenConvention> parse_green_convention(std::string_view s) { return parse_in(kGreens, s); }
std::optional<NormalEncoding> parse_normal_encoding(std::string_view s) { return parse_in(kEncodings, s); }

HeightMapScale read_height_map_scale(const Image& image, const std::string& path) {
    HeightMapScale r;
    auto number = [&](const char* key, bool positive) -> std::optional<double> {
        const auto it = image.attributes.find(key);
        if (it == image.attributes.end()) return std::nullopt;
        const std::string& text = it->second;
        double v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        const bool ok = !text.empty() && ec == std::errc{} && end == text.data() + text.size() && std::isfinite(v) &&
                        (!positive || v > 0);
        if (ok) return v;
        r.problems.push_back(path + ": invalid " + key + " '" + text + "' (expected a " +
                             (positive ? "positive " : "") + "finite number); ignored");
        return std::nullopt;
    };
    r.height_scale = number(kMetaHeightScale, false);
    r.extent = number(kMetaExtent, true);
    return r;
}

void set_normal_map_info(Image& image, const NormalMapInfo& info) {
    image.attributes[kMetaKind] = "normal";
    image.attributes[kMetaSpace] = std::string(to_string(info.space));
    image.attributes[kMetaFrame] = std::string(to_string(info.frame));
    image.attributes[kMetaGreen] = std::string(to_string(info.green));
    image.attributes[kMetaEncoding] = std::string(to_string(info.encoding));
    image.attributes[kMetaGenerator] = std::string("relief ") + version();
}

NormalMapInfo get_normal_map_info(const Image& image, const std::string& path) {
    NormalMapInfo info;
    const std::string kind = image.attribute(kMetaKind);
    if (kind.empty()) return info;
    if (kind != "normal")
        throw Error(path + ": this is a relief '" + kind + "' map, not a normal map");
    info.from_metadata = true;
    auto get = [&](const char* key, auto parse, auto& field) {
        const std::string v = image.attribute(key);
        if (v.empty()) return;
        auto parsed = parse(v);
        if (!parsed) throw Error(path + ": unknown " + key + " value '" + v + "'");
        field = *parsed;
    };
    get(kMetaSpace, parse_normal_space, info.space);
    get(kMetaFrame, parse_tangent_frame, info.frame);
    get(kMetaGreen, parse_green_convention, info.green);
    get(kMetaEncoding, parse_normal_encoding, info.encoding);
    return info;
}

}  // namespace relief
