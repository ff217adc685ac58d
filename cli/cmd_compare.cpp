// relief compare: error figures between an image and a reference, with idiff's exit
// codes for the verdicts: 0 pass, 1 warning, 2 failure, 3 size mismatch, 4 file error
// (unreadable input or unwritable --diff); usage errors exit 64 (kExitCompareUsage), which
// no verdict uses. Metric definitions: shade/compare.h, docs/shade.md.
#include <fmt/format.h>

#include "bake/map_metadata.h"
#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/parse.h"
#include "shade/compare.h"
#include "shade/maps.h"

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

namespace relief::cli {

namespace {

enum CompareExit : int { kPass = 0, kWarn = 1, kFail = 2, kSizeMismatch = 3, kFileError = 4 };

struct CompareOpts {
    std::string a, b;
    std::optional<std::string> metric;  ///< default: angle-mean for two normal maps, else nmse
    std::optional<double> fail, warn;   ///< default: per metric (metric_defaults)
    double threshold = 1e-6;
    bool normals = false;
    bool all_channels = false;
    std::string diff;
    double diff_scale = 1.0;
    bool json = false;
};

constexpr std::array<const char*, 7> kMetrics = {"nmse", "mse", "psnr", "max", "mean", "angle-mean", "angle-max"};

bool is_angle_metric(const std::string& m) { return m == "angle-mean" || m == "angle-max"; }

// Default --warn and --fail of a metric: angles in degrees, the rest as idiff-style errors.
std::pair<double, double> metric_defaults(const std::string& m) {
    if (is_angle_metric(m)) return {0.1, 1.0};
    return {1e-6, 1e-4};
}

// The value the thresholds apply to, and whether larger is worse.
double metric_value(const std::string& metric, const CompareResult& r, bool& larger_is_worse) {
    larger_is_worse = metric != "psnr";
    if (metric == "nmse") return r.nmse;
    if (metric == "mse") return r.mse;
    if (metric == "max") return r.max_abs;
    if (metric == "mean") return r.mean_abs;
    if (metric == "psnr") return r.psnr_db;
    if (metric == "angle-mean") return r.mean_angle_deg;
    return r.max_angle_deg;
}

Image decoded_normals(const Image& img, const std::string& path) {
    MapReport ignored;
    LoadedNormalMap m = decode_normal_map(img, path, {}, TextureWrap::Repeat, ignored);
    return texture_to_image(m.texture);
}

// Reads an input; a read failure is a verdict (4, as idiff), a budget refusal a usage error.
std::optional<Image> read_input(const std::string& path) {
    try {
        return read_image(path);
    } catch (const Error& e) {
        if (e.kind() == ErrorKind::Usage) throw;
        log_error(e.what());
        return std::nullopt;
    }
}

// JSON numbers: finite values as numbers; infinities (PSNR of equal images, NMSE against an
// all-zero reference) as the string "inf" (JSON has no infinity; docs/json.md's number|"inf").
// NaN cannot occur (non-finite samples are counted apart); null if it ever did.
nlohmann::json number(double v) {
    if (std::isfinite(v)) return nlohmann::json(v);
    if (std::isinf(v)) return nlohmann::json(v > 0 ? "inf" : "-inf");
    return nlohmann::json(nullptr);
}

int run_compare(const GlobalOptions& g, const CompareOpts& o) {
    if (o.metric && std::find(kMetrics.begin(), kMetrics.end(), *o.metric) == kMetrics.end())
        throw Error("--metric '" + *o.metric + "': unknown (known: nmse, mse, psnr, max, mean, angle-mean, angle-max)",
                    ErrorKind::Usage);
    if (!o.diff.empty()) {
        check_output_not_input(o.diff, {o.a, o.b}, "--diff");
        try {
            check_writable_path(o.diff);
        } catch (const Error& e) {
            log_error(e.what());
            return kFileError;
        }
    }
    std::optional<Image> ra = read_input(o.a), rb = read_input(o.b);
    if (!ra || !rb) return kFileError;
    Image a = std::move(*ra), b = std::move(*rb);
    if (a.width != b.width || a.height != b.height) {
        log_error(fmt::format("{} is {}x{} but {} is {}x{}", o.a, a.width, a.height, o.b, b.width, b.height));
        return kSizeMismatch;
    }
    if (a.channels != b.channels) {
        const int keep = std::min(a.channels, b.channels);
        log_warning(fmt::format("{} has {} channels and {} has {}; comparing the first {}", o.a, a.channels, o.b,
                                b.channels, keep));
        auto trim = [keep](const Image& src) {
            Image t(src.width, src.height, keep);
            for (std::size_t i = 0; i < static_cast<std::size_t>(src.width) * src.height; ++i)
                for (int c = 0; c < keep; ++c) t.pixels[i * keep + c] = src.pixels[i * src.channels + c];
            return t;
        };
        a = trim(a);
        b = trim(b);
    }
    const bool as_normals = o.normals || (a.attribute(kMetaKind) == "normal" && b.attribute(kMetaKind) == "normal");
    const std::string metric = o.metric.value_or(as_normals ? "angle-mean" : "nmse");
    if (is_angle_metric(metric) && !as_normals)
        throw Error("--metric " + metric + ": needs normal maps (--normals, or both files with relief normal-map "
                    "metadata)", ErrorKind::Usage);
    const auto [default_warn, default_fail] = metric_defaults(metric);
    const double warn = o.warn.value_or(default_warn), fail = o.fail.value_or(default_fail);

    CompareOptions co;
    co.all_channels = o.all_channels;
    co.threshold = o.threshold;
    CompareResult r = compare_images(a, b, co);
    if (as_normals) {
        try {
            compare_normals(decoded_normals(a, o.a), decoded_normals(b, o.b), r);
        } catch (const Error& e) {
            if (e.kind() == ErrorKind::Usage) throw;
            log_error(e.what());
            return kFileError;
        }
    }
    if (!o.diff.empty()) {
        try {
            ImageWriteOptions w;
            w.color_space = "Linear";
            write_image(o.diff, difference_image(a, b, o.diff_scale), w);
        } catch (const Error& e) {
            if (e.kind() == ErrorKind::Usage) throw;
            log_error(e.what());
            return kFileError;
        }
    }
    bool larger_is_worse = true;
    const double value = metric_value(metric, r, larger_is_worse);
    auto worse = [&](double v, double limit) { return larger_is_worse ? v > limit : v < limit; };
    // Non-finite values in only one image (or different ones) fail whatever the metric says.
    const bool nonfinite_fail = r.nonfinite_mismatched > 0;
    const int status = nonfinite_fail || std::isnan(value) || worse(value, fail) ? kFail
                       : worse(value, warn)                                      ? kWarn
                                                                                 : kPass;
    const char* verdict = status == kPass ? "PASS" : status == kWarn ? "WARNING" : "FAILURE";

    if (o.json) {
        nlohmann::json j;
        j["a"] = o.a;
        j["b"] = o.b;
        j["width"] = a.width;
        j["height"] = a.height;
        j["values"] = r.values;
        j["nmse"] = number(r.nmse);
        j["mse"] = number(r.mse);
        j["psnr_db"] = number(r.psnr_db);
        j["max_abs"] = number(r.max_abs);
        j["max_at"] = {r.max_x, r.max_y};
        j["mean_abs"] = number(r.mean_abs);
        j["differing"] = r.differing;
        j["nonfinite"] = {{"a", r.nonfinite_a},
                          {"b", r.nonfinite_b},
                          {"matched", r.nonfinite_matched},
                          {"mismatched", r.nonfinite_mismatched}};
        if (r.nonfinite_mismatched) j["nonfinite"]["first_mismatch_at"] = {r.nonfinite_x, r.nonfinite_y};
        if (r.angles) {
            j["mean_angle_deg"] = number(r.mean_angle_deg);
            j["max_angle_deg"] = number(r.max_angle_deg);
        }
        j["metric"] = metric;
        j["value"] = number(value);
        j["warn"] = warn;
        j["fail"] = fail;
        j["result"] = verdict;
        std::fputs((j.dump(2) + "\n").c_str(), stdout);
        return status;
    }
    if (!g.quiet || status != kPass) {
        auto num = [](double v, const char* spec) {
            return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : std::string(v > 0 ? "inf" : "-inf");
        };
        std::string s = fmt::format("{} vs {} (reference): {}x{}, {} values\n", o.a, o.b, a.width, a.height, r.values);
        s += fmt::format("  NMSE       {}\n  PSNR       {} dB\n  max abs    {} at ({}, {})\n  mean abs   {}\n",
                         num(r.nmse, "{:.6g}"), num(r.psnr_db, "{:.3f}"), num(r.max_abs, "{:.6g}"), r.max_x, r.max_y,
                         num(r.mean_abs, "{:.6g}"));
        s += fmt::format("  differing  {} values > {:g} ({:.4f}%)\n", r.differing, o.threshold,
                         r.values ? 100.0 * static_cast<double>(r.differing) / static_cast<double>(r.values) : 0.0);
        if (r.nonfinite_a || r.nonfinite_b) {
            s += fmt::format("  non-finite {} values in A, {} in B: {} equal in both (left out of the figures), {} in "
                             "one only or different",
                             r.nonfinite_a, r.nonfinite_b, r.nonfinite_matched, r.nonfinite_mismatched);
            if (r.nonfinite_mismatched) s += fmt::format(" (first at ({}, {}))", r.nonfinite_x, r.nonfinite_y);
            s += "\n";
        }
        if (r.angles)
            s += fmt::format("  angle      mean {:.4f} deg, max {:.4f} deg\n", r.mean_angle_deg, r.max_angle_deg);
        if (nonfinite_fail)
            s += fmt::format("  {}: {} non-finite values differ (any such value fails); {} = {}\n", verdict,
                             r.nonfinite_mismatched, metric, num(value, "{:.6g}"));
        else
            s += fmt::format("  {}: {} = {} (warn {}{:g}, fail {}{:g})\n", verdict, metric, num(value, "{:.6g}"),
                             larger_is_worse ? ">" : "<", warn, larger_is_worse ? ">" : "<", fail);
        std::fputs(s.c_str(), stdout);
    }
    return status;
}

Action setup_compare(CLI::App& app, const GlobalOptions& g) {
    auto o = std::make_shared<CompareOpts>();
    auto* cmd = app.add_subcommand("compare", "Compare an image with a reference: NMSE, PSNR, max error, angles; "
                                              "exit 0 pass, 1 warn, 2 fail, 3 size mismatch, 4 file error, 64 usage "
                                              "error");
    cmd->add_option("a", o->a, "Image to check")->required();
    cmd->add_option("b", o->b, "Reference image")->required();
    cmd->add_option_function<std::string>(
        "--metric", [o](const std::string& m) { o->metric = m; },
        "What --warn/--fail apply to: nmse (default), mse, psnr (dB, smaller is worse), max, mean, angle-mean "
        "(default for two normal maps), angle-max (degrees, normal maps)");
    // Any finite threshold (PSNR thresholds are dB and may be negative); never NaN or empty.
    cmd->add_option_function<std::string>(
        "--fail", [o](const std::string& t) { o->fail = parse_real(t, "--fail", -1e300, 1e300); },
        "Failure threshold of the metric (default 1e-4; angles: 1 degree)");
    cmd->add_option_function<std::string>(
        "--warn", [o](const std::string& t) { o->warn = parse_real(t, "--warn", -1e300, 1e300); },
        "Warning threshold of the metric (default 1e-6; angles: 0.1 degree)");
    add_real_option(cmd, "--threshold", o->threshold, "A value differs when |A - B| exceeds this (default 1e-6)", 0,
                    1e300);
    cmd->add_flag("--normals", o->normals, "Decode both as normal maps and report angular errors (automatic when "
                                           "both carry relief normal-map metadata)");
    cmd->add_flag("--all-channels", o->all_channels, "Compare every channel, alpha too (default: the first three)");
    cmd->add_option("--diff", o->diff, "Write |A - B| x --diff-scale here (never over A or B)");
    add_real_option(cmd, "--diff-scale", o->diff_scale, "Scale of the difference image (default 1)", 0, 1e30,
                    /*lower_open=*/true);
    cmd->add_flag("--json", o->json, "Print JSON (infinite figures as null)");
    return [cmd, o, &g]() -> int { return *cmd ? run_compare(g, *o) : -1; };
}

}  // namespace

RELIEF_REGISTER_COMMAND(compare, 40, setup_compare);

}  // namespace relief::cli
