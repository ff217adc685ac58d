#pragma once
// What a baked map holds, recorded in the file's metadata so `relief shade` and
// `relief compare` read it correctly without flags. Each enum has a parse/to_string pair
// whose spellings are the CLI's.
#include "core/image.h"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace relief {

/// Which tangent frame a tangent-space map is expressed in.
enum class TangentFrame {
    MikkTSpace,  ///< per-corner MikkTSpace tangent with sign; bitangent = sign * cross(N, T)
    NormalOnly,  ///< the seed's frame built from the normal alone (digest 5.3)
};
/// Which space the stored normals are in.
enum class NormalSpace { Tangent, Object };
/// Green-channel convention: OpenGL (+Y = +bitangent) or DirectX (+Y = -bitangent).
enum class GreenConvention { OpenGL, DirectX };
/// How a normal is packed into the channels.
enum class NormalEncoding {
    Rgb,         ///< three channels, value = 0.5 * n + 0.5
    Polar,       ///< two channels of angles (see docs/maps.md)
    Octahedral,  ///< two channels, hemi-/full-octahedral mapping
};

std::string_view to_string(TangentFrame v);
std::string_view to_string(NormalSpace v);
std::string_view to_string(GreenConvention v);
std::string_view to_string(NormalEncoding v);
std::optional<TangentFrame> parse_tangent_frame(std::string_view s);
std::optional<NormalSpace> parse_normal_space(std::string_view s);
std::optional<GreenConvention> parse_green_convention(std::string_view s);
std::optional<NormalEncoding> parse_normal_encoding(std::string_view s);

/// Metadata of a normal map. Defaults describe what other bakers write: tangent space,
/// MikkTSpace, OpenGL green, RGB.
struct NormalMapInfo {
    NormalSpace space = NormalSpace::Tangent;
    TangentFrame frame = TangentFrame::MikkTSpace;
    GreenConvention green = GreenConvention::OpenGL;
    NormalEncoding encoding = NormalEncoding::Rgb;
    bool from_metadata = false;  ///< false: the file had no relief metadata; defaults assumed
};

/// Metadata keys ("relief:*").
inline constexpr const char* kMetaKind = "relief:kind";
inline constexpr const char* kMetaSpace = "relief:space";
inline constexpr const char* kMetaFrame = "relief:frame";
inline constexpr const char* kMetaGreen = "relief:green";
inline constexpr const char* kMetaEncoding = "relief:encoding";
inline constexpr const char* kMetaGenerator = "relief:generator";
inline constexpr const char* kMetaOptions = "relief:options";
/// The up-to-date key of the job that wrote the file (jobs/job_key.h).
inline constexpr const char* kMetaJobKey = "relief:job-key";

/// A height map's world scale (relief:height_scale, relief:extent; mesh/assets.h), as written by
/// relief demo. A key that is absent is nullopt; a key that is present but not a finite
/// number (or, for the extent, not positive) is nullopt too and described in `problems`
/// ("PATH: invalid relief:extent '0' (expected a positive finite number); ignored"), so a
/// caller can tell "no metadata" from "bad metadata" and warn.
struct HeightMapScale {
    std::optional<double> height_scale;
    std::optional<double> extent;
    std::vector<std::string> problems;
};
HeightMapScale read_height_map_scale(const Image& image, const std::string& path);

/// Writes the map description into image.attributes (kind "normal").
void set_normal_map_info(Image& image, const NormalMapInfo& info);
/// Reads the description back; absent keys keep the defaults (from_metadata = false when
/// there is no relief:kind at all). Throws relief::Error naming `path` for values it does
/// not know.
NormalMapInfo get_normal_map_info(const Image& image, const std::string& path);

}  // namespace relief
