// Cost of relief's checked atomic image write (core/image_io.cpp write_image: the checked
// IOProxy, fsync of the file, rename, fsync of the directory) against OpenImageIO writing the
// same 16-bit PNG straight to its file (its own stdio proxy, no sync): the same encoder and
// settings (zlib level 1, "up" filter, as bake/bake_maps.cpp writes maps), so the ratio of
// the two rows is the price of durability and error checking. Rows of one run compare (the
// machine is shared).
//   relief_bench --benchmark_filter=WritePng
#include <fmt/format.h>

#include "bake/height_to_normal.h"
#include "core/image_io.h"
#include "mesh/assets.h"

#include <OpenImageIO/imageio.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>

using namespace relief;

namespace {

// A 2048^2 normal map of the embedded relief height field: smooth data, as baked maps are.
const Image& normal_map_2048() {
    static const Image img = [] {
        const ReliefHeightField field;
        const int n = 2048;
        Image h(n, n, 1);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x)
                h.at(x, y) = static_cast<float>(field.height(2.0 * (x + 0.5) / n - 1.0, 1.0 - 2.0 * (y + 0.5) / n) /
                                                field.max_height());
        HeightToNormalOptions o;
        o.scale_texels = 0.064 * 1024;
        Image nrm = height_to_normals(h, o);
        for (float& v : nrm.pixels) v = 0.5f * v + 0.5f;
        return nrm;
    }();
    return img;
}

std::string bench_dir() {
    const char* env = std::getenv("RELIEF_BENCH_DIR");
    const std::filesystem::path d = env && *env ? std::filesystem::path(env) : std::filesystem::temp_directory_path();
    return (d / ("relief-write-bench-" + std::to_string(::getpid()))).string();
}

void BM_WritePng16_Relief(benchmark::State& state) {
    const Image& img = normal_map_2048();
    const std::string dir = bench_dir();
    std::filesystem::create_directories(dir);
    const std::string path = dir + "/map.png";
    ImageWriteOptions w;
    w.pixel_type = PixelType::UInt16;
    w.png_compression = 1;
    w.png_filter = 32;
    for (auto _ : state) write_image(path, img, w);
    state.SetBytesProcessed(state.iterations() * int64_t(std::filesystem::file_size(path)));
    std::filesystem::remove_all(dir);
}
BENCHMARK(BM_WritePng16_Relief)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

void BM_WritePng16_PlainOiio(benchmark::State& state) {
    const Image& img = normal_map_2048();
    const std::string dir = bench_dir();
    std::filesystem::create_directories(dir);
    const std::string path = dir + "/map.png";
    for (auto _ : state) {
        // What write_image did before: quantize, OIIO opens the file by name.
        std::vector<uint16_t> q(img.pixels.size());
        for (std::size_t i = 0; i < q.size(); ++i)
            q[i] = static_cast<uint16_t>(std::lround(std::clamp(img.pixels[i], 0.0f, 1.0f) * 65535.0f));
        OIIO::ImageSpec spec(img.width, img.height, img.channels, OIIO::TypeDesc::UINT16);
        spec.attribute("png:compressionLevel", 1);
        spec.attribute("png:filter", 32);
        auto out = OIIO::ImageOutput::create(path);
        if (!out || !out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT16, q.data()) || !out->close())
            state.SkipWithError("OIIO write failed");
    }
    state.SetBytesProcessed(state.iterations() * int64_t(std::filesystem::file_size(path)));
    std::filesystem::remove_all(dir);
}
BENCHMARK(BM_WritePng16_PlainOiio)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace
