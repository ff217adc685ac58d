#include <fmt/format.h>

#include "shade/colour.h"

#include "core/error.h"
#include "core/parallel.h"

#include <OpenColorIO/OpenColorIO.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <vector>

namespace OCIO = OCIO_NAMESPACE;

namespace relief {
namespace {

// scene-linear Rec.709 -> sRGB display, the sRGB piecewise curve (IEC 61966-2-1).
OCIO::ConstConfigRcPtr builtin_config() {
    auto cfg = OCIO::Config::Create();
    auto lin = OCIO::ColorSpace::Create();
    lin->setName("linear");
    lin->setFamily("scene-linear");
    cfg->addColorSpace(lin);
    auto curve = OCIO::ExponentWithLinearTransform::Create();
    const double gamma[4] = {2.4, 2.4, 2.4, 1.0}, offset[4] = {0.055, 0.055, 0.055, 0.0};
    curve->setGamma(gamma);
    curve->setOffset(offset);
    curve->setDirection(OCIO::TRANSFORM_DIR_INVERSE);
    auto srgb = OCIO::ColorSpace::Create();
    srgb->setName("sRGB");
    srgb->setTransform(curve, OCIO::COLORSPACE_DIR_FROM_REFERENCE);
    cfg->addColorSpace(srgb);
    cfg->setRole(OCIO::ROLE_SCENE_LINEAR, "linear");
    cfg->setRole(OCIO::ROLE_DEFAULT, "linear");
    cfg->addDisplayView("sRGB", "Standard", "sRGB", "");
    cfg->setActiveDisplays("sRGB");
    cfg->validate();
    return cfg;
}

}  // namespace

class ColourConfig {
public:
    OCIO::ConstConfigRcPtr config;
    std::string source;
};

namespace {

struct Resolved {
    OCIO::ConstConfigRcPtr config;
    std::string source;  // where the config came from
    std::string input, display, view;
};

std::string names(int n, const std::function<const char*(int)>& name) {
    std::string s;
    for (int i = 0; i < n; ++i) s += std::string(s.empty() ? "" : ", ") + name(i);
    return s.empty() ? "none" : s;
}

Resolved resolve(const ColourOptions& o) {
    Resolved r;
    const std::shared_ptr<const ColourConfig> loaded = o.loaded ? o.loaded : load_colour_config(o);
    r.config = loaded->config;
    r.source = loaded->source;
    try {
        r.input = o.input_space.empty() ? std::string(r.config->getColorSpace(OCIO::ROLE_SCENE_LINEAR)
                                                          ? r.config->getColorSpace(OCIO::ROLE_SCENE_LINEAR)->getName()
                                                          : "")
                                        : o.input_space;
        const OCIO::ConstConfigRcPtr& cfg = r.config;
        const std::string displays =
            names(cfg->getNumDisplays(), [&](int i) { return cfg->getDisplay(i); });
        if (!o.display.empty()) {
            bool known = false;
            for (int i = 0; i < cfg->getNumDisplays(); ++i) known = known || o.display == cfg->getDisplay(i);
            if (!known)
                throw Error(fmt::format("--display '{}': colour config {} has no such display (displays: {})",
                                        o.display, r.source, displays),
                            ErrorKind::Usage);
        }
        r.display = o.display.empty() ? cfg->getDefaultDisplay() : o.display;
        if (!o.view.empty()) {
            const char* d = r.display.c_str();
            bool known = false;
            for (int i = 0; i < cfg->getNumViews(d); ++i) known = known || o.view == cfg->getView(d, i);
            if (!known)
                throw Error(fmt::format("--view '{}': display '{}' of colour config {} has no such view (views: {})",
                                        o.view, r.display, r.source,
                                        names(cfg->getNumViews(d), [&](int i) { return cfg->getView(d, i); })),
                            ErrorKind::Usage);
        }
        r.view = o.view.empty() ? cfg->getDefaultView(r.display.c_str()) : o.view;
    } catch (const OCIO::Exception& e) {
        throw Error(fmt::format("colour config {}: {}", r.source, e.what()));
    }
    if (r.input.empty()) throw Error("colour config " + r.source + ": has no scene_linear role; pass --colorspace");
    return r;
}

}  // namespace

std::string colour_config_identity(const ColourOptions& o) {
    if (!o.config_path.empty()) return "file:" + o.config_path;
    if (const char* env = std::getenv("OCIO"); env && *env) return std::string("$OCIO=") + env;
    return "built-in";
}

std::shared_ptr<const ColourConfig> load_colour_config(const ColourOptions& o) {
    auto c = std::make_shared<ColourConfig>();
    // Where the config comes from, named before anything can fail.
    std::string file;
    if (!o.config_path.empty()) {
        file = o.config_path;
        c->source = "--colorconfig " + o.config_path;
    } else if (const char* env = std::getenv("OCIO"); env && *env) {
        file = env;
        c->source = std::string("$OCIO=") + env;
    } else {
        c->source = "built-in sRGB";
    }
    if (!file.empty()) {
        std::error_code ec;
        if (!std::filesystem::exists(file, ec))
            throw Error(fmt::format("colour config {}: no such file", c->source), ErrorKind::Input);
        if (std::filesystem::is_directory(file, ec))
            throw Error(fmt::format("colour config {}: is a directory, not an OpenColorIO config", c->source),
                        ErrorKind::Input);
    }
    try {
        c->config = file.empty() ? builtin_config() : OCIO::Config::CreateFromFile(file.c_str());
    } catch (const OCIO::Exception& e) {
        throw Error(fmt::format("colour config {}: {}", c->source, e.what()), ErrorKind::Input);
    }
    return c;
}

std::string colour_config_source(const ColourConfig& config) { return config.source; }

std::string describe_display_transform(const ColourOptions& options) {
    const Resolved r = resolve(options);
    return fmt::format("{} config, {} -> display '{}' view '{}'", r.source, r.input, r.display, r.view);
}

namespace {

// Applies a processor to the first three channels of an image, in bands of rows on all
// cores (an OCIO CPU processor may be used from several threads at once; each band is
// independent, so the result does not depend on the split).
void apply_processor(Image& image, const OCIO::ConstCPUProcessorRcPtr& cpu) {
    const std::size_t row = static_cast<std::size_t>(image.width) * image.channels;
    parallel_for(0, image.height, 32, [&](int64_t y0, int64_t y1) {
        const long rows = static_cast<long>(y1 - y0);
        float* base = image.pixels.data() + static_cast<std::size_t>(y0) * row;
        if (image.channels == 3 || image.channels == 4) {
            OCIO::PackedImageDesc desc(base, image.width, rows, image.channels);
            cpu->apply(desc);
            return;
        }
        const std::size_t n = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(rows);
        std::vector<float> rgb(n * 3);
        for (std::size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) rgb[3 * i + c] = base[i * image.channels + c];
        OCIO::PackedImageDesc d3(rgb.data(), image.width, rows, 3);
        cpu->apply(d3);
        for (std::size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) base[i * image.channels + c] = rgb[3 * i + c];
    });
}

// A transform without channel crosstalk maps each channel through its own curve, so it is
// evaluated by OCIO once on a ramp of kRampSize values over [0, 1] per channel and
// interpolated linearly per pixel (max error 1.8e-7 against OCIO per pixel for the built-in
// sRGB curve, far below a 16-bit step); values outside [0, 1] go through OCIO itself.
constexpr int kRampSize = 65536;

void apply_separable(Image& image, const OCIO::ConstCPUProcessorRcPtr& cpu) {
    std::vector<float> ramp(static_cast<std::size_t>(kRampSize) * 3);
    for (int i = 0; i < kRampSize; ++i)
        for (int c = 0; c < 3; ++c) ramp[3 * static_cast<std::size_t>(i) + c] = static_cast<float>(i) / (kRampSize - 1);
    OCIO::PackedImageDesc rd(ramp.data(), kRampSize, 1, 3);
    cpu->apply(rd);
    const float scale = static_cast<float>(kRampSize - 1);
    const std::size_t npx = static_cast<std::size_t>(image.width) * image.height;
    const int ch = image.channels;
    parallel_for(0, static_cast<int64_t>(npx), 1 << 14, [&](int64_t b, int64_t e) {
        for (int64_t i = b; i < e; ++i) {
            float* p = image.pixels.data() + static_cast<std::size_t>(i) * ch;
            bool inside = true;
            for (int c = 0; c < 3; ++c) inside = inside && p[c] >= 0.0f && p[c] <= 1.0f;
            if (!inside) {
                float rgb[3] = {p[0], p[1], p[2]};
                cpu->applyRGB(rgb);
                p[0] = rgb[0];
                p[1] = rgb[1];
                p[2] = rgb[2];
                continue;
            }
            for (int c = 0; c < 3; ++c) {
                const float x = p[c] * scale;
                const int k = std::min(static_cast<int>(x), kRampSize - 2);
                const float f = x - static_cast<float>(k);
                const float a = ramp[3 * static_cast<std::size_t>(k) + c], b2 = ramp[3 * static_cast<std::size_t>(k + 1) + c];
                p[c] = a + f * (b2 - a);
            }
        }
    });
}

}  // namespace

void convert_to_scene_linear(Image& image, const std::string& from, const ColourOptions& options) {
    if (image.channels < 3) throw Error("colour conversion needs an RGB image", ErrorKind::Internal);
    const Resolved r = resolve(options);
    try {
        if (!r.config->getColorSpace(from.c_str())) {
            std::string known;
            for (int i = 0; i < r.config->getNumColorSpaces(); ++i)
                known += std::string(known.empty() ? "" : ", ") + r.config->getColorSpaceNameByIndex(i);
            throw Error(fmt::format("colour config {}: no colour space '{}' (known: {})", r.source, from, known),
                        ErrorKind::Usage);
        }
        apply_processor(image, r.config->getProcessor(from.c_str(), r.input.c_str())->getDefaultCPUProcessor());
    } catch (const OCIO::Exception& e) {
        throw Error(fmt::format("colour config {}: {}", r.source, e.what()));
    }
}

void apply_display_transform(Image& image, const ColourOptions& options) {
    if (image.channels < 3) throw Error("display transform needs an RGB image", ErrorKind::Internal);
    const Resolved r = resolve(options);
    try {
        auto t = OCIO::DisplayViewTransform::Create();
        t->setSrc(r.input.c_str());
        t->setDisplay(r.display.c_str());
        t->setView(r.view.c_str());
        auto cpu = r.config->getProcessor(t)->getDefaultCPUProcessor();
        const bool large = static_cast<std::size_t>(image.width) * image.height > static_cast<std::size_t>(kRampSize);
        if (cpu->hasChannelCrosstalk() || !large) apply_processor(image, cpu);
        else apply_separable(image, cpu);
    } catch (const OCIO::Exception& e) {
        throw Error(fmt::format("colour config {}: {}", r.source, e.what()));
    }
    for (float& v : image.pixels) v = std::clamp(v, 0.0f, 1.0f);
}

}  // namespace relief
