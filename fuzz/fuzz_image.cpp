// libFuzzer entry point for image reading and its validation as a height map and as a normal
// map: core read_image (header bounds against the file size, OIIO errors), bake's
// height_to_normals, shade's decode_normal_map. Any input must give a result or a
// relief::Error, never a crash, a hang or an allocation beyond the memory budget.
// Build and run: scripts/fuzz.sh
#include <fmt/format.h>

#include "bake/height_to_normal.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/memory_budget.h"
#include "fuzz/fuzz_input_file.h"
#include "shade/maps.h"

#include <cstdio>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    relief::set_memory_budget(512ull << 20);
    const std::string path = relief::fuzz::input_file(data, size, "image");
    try {
        const relief::Image img = relief::read_image(path);
        try {
            relief::HeightToNormalOptions h;
            h.nthreads = 1;
            h.source = path;
            h.channel = 0;
            (void)relief::height_to_normals(img, h);
        } catch (const relief::Error&) {
        }
        try {
            relief::MapReport report;
            (void)relief::decode_normal_map(img, path, {}, relief::TextureWrap::Repeat, report);
        } catch (const relief::Error&) {
        }
    } catch (const relief::Error&) {
    }
    std::remove(path.c_str());
    return 0;
}
