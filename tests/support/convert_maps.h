#pragma once
// What the relief convert tests share: a scratch folder per test, the demo assets' normal
// maps written to files, running a ConvertJob as the command does, and decoding and
// measuring maps independently of the code under test (rgb: c -> 2c - 1, nothing else).
#include "bake/height_to_normal.h"
#include "bake/normal_image.h"
#include "bake/ray_bake.h"
#include "core/image_io.h"
#include "jobs/convert_job.h"
#include "mesh/assets.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace relief::tests {

/// A folder of its own (mkdtemp), removed with everything in it.
struct Scratch {
    std::filesystem::path dir;
    Scratch() {
        std::string tmpl = (std::filesystem::temp_directory_path() / "relief-convert-XXXXXX").string();
        if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
        dir = tmpl;
    }
    ~Scratch() {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
    Scratch(const Scratch&) = delete;
    Scratch& operator=(const Scratch&) = delete;
    std::string operator/(const std::string& name) const { return (dir / name).string(); }
    /// Names of the files in the folder, sorted.
    std::vector<std::string> files() const {
        std::vector<std::string> v;
        for (const auto& e : std::filesystem::directory_iterator(dir)) v.push_back(e.path().filename().string());
        std::sort(v.begin(), v.end());
        return v;
    }
};

/// Runs a convert job as `relief convert` does (validated, with its key).
inline jobs::JobResult convert(jobs::ConvertJob job) {
    jobs::validate(job);
    jobs::JobContext ctx;
    ctx.job_key = jobs::job_key(job);
    return jobs::run(job, ctx);
}

inline jobs::ConvertJob convert_job(const std::string& in, const std::string& out) {
    jobs::ConvertJob j;
    j.input = in;
    j.output = out;
    return j;
}

/// The plane asset's relief as unit tangent-space normals (central differences), `size`^2.
inline Image plane_relief_normals(int size) {
    const ReliefHeightField field;
    const Image h = height_field_image(field, size);
    HeightToNormalOptions o;
    o.filter = HeightFilter::CentralDifference;
    o.scale_texels = field.max_height() * size / 2.0;
    return height_to_normals(h, o);
}

/// Writes unit normals as an rgb tangent-space map (OpenGL, MikkTSpace) with relief's
/// metadata.
inline void write_normal_map(const std::string& path, const Image& normals, PixelType type,
                             NormalSpace space = NormalSpace::Tangent) {
    Image enc = encode_normal_image(normals, NormalEncoding::Rgb, space, GreenConvention::OpenGL,
                                    TangentFrame::MikkTSpace, false);
    ImageWriteOptions w;
    w.pixel_type = type;
    w.color_space = "Linear";
    w.png_compression = 1;  // test maps: fast to write
    write_image(path, enc, w);
}

/// c -> 2c - 1 of the first three channels: the stored vector, not renormalized.
inline DVec3 raw_rgb(const Image& img, std::size_t texel) {
    const float* c = img.pixels.data() + texel * img.channels;
    return DVec3(2.0 * c[0] - 1.0, 2.0 * c[1] - 1.0, 2.0 * c[2] - 1.0);
}

inline double angle_deg(const DVec3& a, const DVec3& b) {
    return glm::degrees(std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)));
}

struct Spread {
    double mean = 0, max = 0;
    int64_t count = 0;
    void add(double v) {
        mean += v;
        max = std::max(max, v);
        ++count;
    }
    Spread& done() {
        if (count) mean /= double(count);
        return *this;
    }
};

/// Angles between two rgb maps' decoded normals, over the texels `use` marks (empty: all).
inline Spread rgb_angles(const Image& a, const Image& b, const std::vector<uint8_t>& use = {}) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    Spread s;
    const std::size_t n = std::size_t(a.width) * a.height;
    for (std::size_t i = 0; i < n; ++i)
        if (use.empty() || use[i]) s.add(angle_deg(raw_rgb(a, i), raw_rgb(b, i)));
    return s.done();
}

}  // namespace relief::tests
