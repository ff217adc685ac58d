#include "shade/output.h"

#include "bake/map_metadata.h"
#include "core/error.h"
#include "core/image_io.h"

#include <algorithm>
#include <filesystem>

namespace relief {

bool is_linear_output(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext == ".exr";
}

void write_preview(const std::string& path, const Image& linear, const PreviewWriteOptions& o) {
    if (linear.channels < 3) throw Error("write_preview: needs an RGB image", ErrorKind::Internal);
    ImageWriteOptions w;
    if (!o.job_key.empty()) w.attributes[kMetaJobKey] = o.job_key;
    if (is_linear_output(path)) {
        w.pixel_type = PixelType::Half;
        w.color_space = "Linear";
        write_image(path, linear, w);
        return;
    }
    const int channels = (o.alpha && linear.channels >= 4) ? 4 : 3;
    Image display(linear.width, linear.height, channels);
    for (std::size_t i = 0; i < static_cast<std::size_t>(linear.width) * linear.height; ++i)
        for (int c = 0; c < channels; ++c) display.pixels[i * channels + c] = linear.pixels[i * linear.channels + c];
    apply_display_transform(display, o.colour);
    w.png_compression = 1;  // previews are rewritten often; level 1 writes ~2x faster than 6
    w.pixel_type = o.bits == 16 ? PixelType::UInt16 : PixelType::UInt8;
    w.color_space = "sRGB";
    write_image(path, display, w);
}

void write_preview(const std::string& path, Image&& img, const PreviewWriteOptions& o) {
    if (img.channels < 3) throw Error("write_preview: needs an RGB image", ErrorKind::Internal);
    if (is_linear_output(path)) {
        write_preview(path, static_cast<const Image&>(img), o);
        return;
    }
    apply_display_transform(img, o.colour);
    const int channels = (o.alpha && img.channels >= 4) ? 4 : 3;
    if (channels != img.channels) {
        // Drop the extra channels in place: texel i moves from c i to 3 i <= c i.
        const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
        for (std::size_t i = 0; i < n; ++i)
            for (int c = 0; c < channels; ++c) img.pixels[i * channels + c] = img.pixels[i * img.channels + c];
        img.pixels.resize(n * channels);
        img.channels = channels;
    }
    ImageWriteOptions w;
    if (!o.job_key.empty()) w.attributes[kMetaJobKey] = o.job_key;
    w.pixel_type = o.bits == 16 ? PixelType::UInt16 : PixelType::UInt8;
    w.color_space = "sRGB";
    w.png_compression = 1;
    write_image(path, img, w);
}

}  // namespace relief
