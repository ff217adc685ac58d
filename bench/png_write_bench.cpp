// Writing a baked map as a 16-bit PNG: zlib level x libpng row filter (the bake job's
// --png-compression / --png-filter), on the bumpy sphere's 2048^2 tangent-space normal map,
// the demo's 512^2 AO map and curvature map scaled up, all in one run so the times are
// ratios against OpenImageIO's default (level 6, adaptive filters: the first rows).
// Counters: bytes written and the size relative to the default.
//   relief_bench --benchmark_filter=PngWrite
#include "bake/bake_maps.h"
#include "bake/ray_bake.h"
#include "core/image_io.h"
#include "mesh/assets.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <string>
#include <unistd.h>

using namespace relief;

namespace {

// The encoded 2048^2 maps, baked once: 0 tangent normal map, 1 ambient occlusion.
const Image& map_image(int which) {
    static const std::map<int, Image> maps = [] {
        const DemoAsset a = make_demo_asset("bumpy-sphere");
        BakeSettings s;
        s.width = s.height = 2048;
        s.want_object = s.want_coverage = s.want_distance = false;
        s.want_ao = true;
        s.ao.rays = 16;
        BakeResult r = bake_from_high(a.low, nullptr, a.high, s);
        BakeFields f;
        f.width = f.height = 2048;
        f.tangent = std::move(r.tangent);
        f.ao = std::move(r.ao);
        f.known.resize(r.texel_state.size());
        for (std::size_t i = 0; i < f.known.size(); ++i) f.known[i] = r.texel_state[i] == TexelState::Baked;
        pad_fields(f, PaddingOptions{});
        MapWriteOptions w;
        std::map<int, Image> m;
        m[0] = build_map_image(BakeMap::Normal, f, w, "n.png");
        m[1] = build_map_image(BakeMap::Ao, f, w, "n.png");
        return m;
    }();
    return maps.at(which);
}

void BM_PngWrite(benchmark::State& state) {
    const int which = static_cast<int>(state.range(0));
    const Image& img = map_image(which);
    ImageWriteOptions o;
    o.pixel_type = PixelType::UInt16;
    o.color_space = "Linear";
    o.png_compression = static_cast<int>(state.range(1));
    o.png_filter = static_cast<int>(state.range(2));
    o.png_via_oiio = state.range(3) != 0;
    const std::string path =
        (std::filesystem::temp_directory_path() / ("relief-bench-png-" + std::to_string(getpid()) + ".png")).string();
    for (auto _ : state) write_image(path, img, o);
    const auto bytes = std::filesystem::file_size(path);
    std::filesystem::remove(path);
    // Bytes of OpenImageIO's default (level 6, adaptive, libpng), per image: the first row.
    static std::map<int, double> reference;
    if (o.png_compression == -1 && o.png_filter == -1 && o.png_via_oiio) reference[which] = double(bytes);
    state.counters["bytes"] = double(bytes);
    if (reference.count(which)) state.counters["size_vs_default"] = double(bytes) / reference[which];
    state.counters["MB/s"] = benchmark::Counter(double(img.pixels.size()) * 2.0 * state.iterations() / 1e6,
                                                benchmark::Counter::kIsRate);
    const char* filter = o.png_filter == -1 ? "adaptive" : o.png_filter == 8 ? "none" : o.png_filter == 16 ? "sub"
                         : o.png_filter == 32 ? "up" : o.png_filter == 64 ? "average" : "paeth";
    state.SetLabel(std::string(which == 0 ? "normal rgb16" : "ao grey16") + (o.png_via_oiio ? " libpng" : " relief") +
                   " level " + (o.png_compression < 0 ? std::string("6") : std::to_string(o.png_compression)) + " " +
                   filter);
}
// args: image (0 normal map, 1 AO), zlib level (-1 default), filter bits (-1 adaptive),
// 1 = libpng through OpenImageIO, 0 = relief's encoder. The default first (the reference of
// size_vs_default), then the same settings through both writers.
BENCHMARK(BM_PngWrite)
    ->Args({0, -1, -1, 1})
    ->Args({0, -1, -1, 0})
    ->Args({0, 1, 32, 1})
    ->Args({0, 1, 32, 0})
    ->Args({0, 2, 32, 1})
    ->Args({0, 2, 32, 0})
    ->Args({0, 3, 32, 0})
    ->Args({0, 1, 16, 0})
    ->Args({0, 1, 128, 0})
    ->Args({0, 1, -1, 0})
    ->Args({0, 6, 32, 0})
    ->Args({0, 0, 8, 0})
    ->Args({1, -1, -1, 1})
    ->Args({1, 1, 32, 1})
    ->Args({1, 1, 32, 0})
    ->Args({1, 1, 16, 0})
    ->Args({1, 2, 16, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
