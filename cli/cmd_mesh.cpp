// `relief mesh subdivide` (adaptive or uniform subdivision of a mesh file) and
// `relief mesh subdivision-study` (the measured comparison of docs/subdivision.md).
#include <fmt/format.h>

#include "cli/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parse.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "mesh/subdivide.h"
#include "mesh/surface_error.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

namespace relief::cli {

namespace {

std::string lower_extension(const std::string& path) {
    const auto dot = path.find_last_of('.');
    std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

void write_mesh(const std::string& path, const Mesh& m) {
    const std::string ext = lower_extension(path);
    if (ext == "obj") write_obj(path, m);
    else if (ext == "ply") write_ply(path, m);
    else throw Error(fmt::format("{}: output format must be .obj or .ply", path), ErrorKind::Usage);
}

template <class T>
std::string names_of(const std::vector<T>& all) {
    std::string s;
    for (const T& v : all) s += (s.empty() ? "" : ", ") + std::string(to_string(v));
    return s;
}

struct SubdivideCli {
    std::string in, out;
    double tolerance_deg = 0.0;
    std::string measure = "both", normals = "barycentric", curve = "circular";
    std::size_t max_triangles = SubdivisionOptions{}.max_triangles;
    double edge_texels = 0.0;
    std::optional<Size2> size;  // --size S or WxH
    double edge_length = 0.0;
    std::string uniform;
    int levels = 1;
    bool json = false;
};

int run_subdivide(const GlobalOptions& g, const SubdivideCli& c) {
    const auto curve = parse_edge_curve(c.curve);
    if (!curve) throw Error(fmt::format("--curve '{}': unknown (known: {})", c.curve, names_of(all_edge_curves())), ErrorKind::Usage);
    const auto normals = parse_normal_interpolation(c.normals);
    if (!normals)
        throw Error(fmt::format("--normals '{}': unknown (known: {})", c.normals, normal_interpolation_names()),
                    ErrorKind::Usage);
    check_writable_path(c.out);
    const Mesh in = load_mesh(c.in);
    const auto t0 = std::chrono::steady_clock::now();
    Mesh out;
    nlohmann::json j;
    std::string summary;
    if (!c.uniform.empty()) {
        const auto scheme = parse_uniform_scheme(c.uniform);
        if (!scheme)
            throw Error(fmt::format("--uniform '{}': unknown (known: {})", c.uniform, names_of(all_uniform_schemes())),
                        ErrorKind::Usage);
        out = subdivide_uniform(in, *scheme, c.levels, *curve, *normals, c.max_triangles);
        summary = fmt::format("{}: {} x{} uniform: triangles {} -> {}", c.in, c.uniform, c.levels,
                              in.triangle_count(), out.triangle_count());
        j = {{"scheme", c.uniform}, {"levels", c.levels}};
    } else {
        if (!(c.tolerance_deg > 0.0)) throw Error("--tolerance DEG is required (> 0) unless --uniform is given", ErrorKind::Usage);
        SubdivisionOptions o;
        o.tolerance_deg = c.tolerance_deg;
        const auto measure = parse_deviation_measure(c.measure);
        if (!measure)
            throw Error(fmt::format("--measure '{}': unknown (known: {})", c.measure, names_of(all_deviation_measures())),
                        ErrorKind::Usage);
        o.measure = *measure;
        o.normal_method = *normals;
        o.edge_curve = *curve;
        o.max_triangles = c.max_triangles;
        o.max_edge_length = c.edge_length;
        o.threads = g.threads;
        if (c.edge_texels > 0.0) {
            if (!c.size) throw Error("--edge-texels needs --size S or WxH (the bake resolution)", ErrorKind::Usage);
            o.texture_width_texels = c.size->width;
            o.texture_height_texels = c.size->height;
            o.max_edge_texels = c.edge_texels;
        }
        SubdivisionReport rep;
        out = subdivide_adaptive(in, o, &rep);
        for (const auto& w : rep.warnings) log_warning(c.in + ": " + w);
        summary = fmt::format(
            "{}: triangles {} -> {} in {} passes ({} edges split); max deviation {:.3f} -> {:.3f} deg "
            "(tolerance {:g}: {})",
            c.in, rep.triangles_in, rep.triangles_out, rep.iterations, rep.edges_split, rep.max_deviation_in_deg,
            rep.max_deviation_deg, o.tolerance_deg,
            rep.tolerance_met ? "met" : rep.hit_triangle_cap ? "NOT met, triangle cap reached" : "NOT met");
        j = {{"tolerance_deg", o.tolerance_deg},     {"measure", c.measure},
             {"normals", c.normals},                 {"curve", c.curve},
             {"iterations", rep.iterations},         {"edges_split", rep.edges_split},
             {"max_deviation_in_deg", rep.max_deviation_in_deg},
             {"max_deviation_deg", rep.max_deviation_deg},
             {"tolerance_met", rep.tolerance_met},   {"hit_triangle_cap", rep.hit_triangle_cap},
             {"hit_iteration_cap", rep.hit_iteration_cap},
             {"unresolved_triangles", rep.unresolved_triangles},
             {"hard_edges_in", rep.hard_edges_in},   {"uv_seam_edges_in", rep.uv_seam_edges_in},
             {"warnings", rep.warnings}};
    }
    write_mesh(c.out, out);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    j["input"] = c.in;
    j["output"] = c.out;
    j["triangles_in"] = in.triangle_count();
    j["triangles_out"] = out.triangle_count();
    j["vertices_out"] = out.vertex_count();
    j["seconds"] = secs;
    // The summary is a message (silenced by -q, like bake's); the JSON report is a result.
    if (c.json) std::fputs((j.dump(2) + "\n").c_str(), stdout);
    else if (!g.quiet) std::fputs(fmt::format("{}; wrote {} ({:.2f} s)\n", summary, c.out, secs).c_str(), stdout);
    return kExitOk;
}

// ---- the study --------------------------------------------------------------------------

struct StudyCli {
    std::string csv;
    int grid = 8;
};

struct StudyCase {
    std::string name;
    Mesh mesh;
    std::shared_ptr<const AnalyticSurface> surface;
};

// A flat square with one smooth bump, z = A (1 + cos(pi r / R)) / 2 for r < R: the case where
// most of the surface needs nothing. F = z - h is not a distance function, but |F| is the
// vertical distance, within 1 / cos(max slope) = 1.12 of it here.
class BumpSurface final : public AnalyticSurface {
public:
    static constexpr double kA = 0.1, kR = 0.3;
    static double height(double x, double y) {
        const double r = std::hypot(x, y);
        return r < kR ? kA * 0.5 * (1.0 + std::cos(kPi * r / kR)) : 0.0;
    }
    double implicit(const DVec3& p) const override { return p.z - height(p.x, p.y); }
    DVec3 gradient(const DVec3& p) const override {
        const double r = std::hypot(p.x, p.y);
        if (!(r < kR) || r == 0.0) return DVec3(0, 0, 1);
        const double dh = -kA * 0.5 * kPi / kR * std::sin(kPi * r / kR);
        return DVec3(-dh * p.x / r, -dh * p.y / r, 1.0);
    }
};

Mesh make_bump_plane(int n) {
    Mesh m = make_plane(n);
    m.name = fmt::format("bump-plane-{}", n);
    const BumpSurface s;
    m.normals.resize(m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        Vec3& p = m.positions[i];
        p.z = static_cast<float>(BumpSurface::height(p.x, p.y));
        m.normals[i] = Vec3(s.normal(DVec3(p)));
    }
    m.normal_tris = m.triangles;
    return m;
}

int run_study(const GlobalOptions& g, const StudyCli& c) {
    if (!c.csv.empty()) check_writable_path(c.csv);
    std::vector<StudyCase> cases;
    cases.push_back({"sphere-8x4", make_uv_sphere(8, 4), std::make_shared<SphereSurface>()});
    cases.push_back({"sphere-12x6", make_uv_sphere(12, 6), std::make_shared<SphereSurface>()});
    cases.push_back({"torus-12x6", make_torus(12, 6, 1.0, 0.35), std::make_shared<TorusSurface>(1.0, 0.35)});
    cases.push_back({"bump-16", make_bump_plane(16), std::make_shared<BumpSurface>()});
    const double tolerances[] = {16, 8, 6, 4, 3, 2, 1};

    std::string csv = "case,method,param,triangles,vertices,max_normal_deg,mean_normal_deg,max_facet_deg,"
                      "mean_facet_deg,max_position,mean_position,max_patch_deviation_deg,seconds\n";
    std::string table = fmt::format("{:<12} {:<18} {:>5} {:>8} {:>8} {:>8} {:>8} {:>8} {:>10} {:>10} {:>8}\n", "case",
                                    "method", "param", "tris", "maxN", "meanN", "maxFacet", "meanFac", "maxPos",
                                    "meanPos", "patchDev");
    // patch_dev: the adaptive criterion on the result (vs the curved patch), NaN where it does
    // not apply (the OpenMesh schemes have no patch).
    auto row = [&](const StudyCase& sc, const std::string& method, const std::string& param, const Mesh& m,
                   double secs, double patch_dev) {
        const SurfaceError e = measure_surface_error(m, *sc.surface, c.grid, g.threads);
        csv += fmt::format("{},{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.4f}\n", sc.name, method,
                           param, m.triangle_count(), m.vertex_count(), e.max_normal_deg, e.mean_normal_deg,
                           e.max_facet_deg, e.mean_facet_deg, e.max_position, e.mean_position, patch_dev, secs);
        table += fmt::format("{:<12} {:<18} {:>5} {:>8} {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f} {:>10.3e} {:>10.3e} {:>8.3f}\n",
                             sc.name, method, param, m.triangle_count(), e.max_normal_deg, e.mean_normal_deg,
                             e.max_facet_deg, e.mean_facet_deg, e.max_position, e.mean_position, patch_dev);
    };
    using clock = std::chrono::steady_clock;
    for (const StudyCase& sc : cases) {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        row(sc, "input", "0", sc.mesh, 0.0, nan);
        for (EdgeCurve curve : {EdgeCurve::Circular, EdgeCurve::PNCubic}) {
            for (double tol : tolerances) {
                SubdivisionOptions o;
                o.tolerance_deg = tol;
                o.edge_curve = curve;
                o.threads = g.threads;
                const auto t0 = clock::now();
                SubdivisionReport rep;
                const Mesh m = subdivide_adaptive(sc.mesh, o, &rep);
                row(sc, fmt::format("adaptive-{}", to_string(curve)), fmt::format("{:g}", tol), m,
                    std::chrono::duration<double>(clock::now() - t0).count(), rep.max_deviation_deg);
            }
            for (int level = 1; level <= 4; ++level) {
                const auto t0 = clock::now();
                SubdivisionReport rep;
                const Mesh m = subdivide_uniform(sc.mesh, UniformScheme::Midpoint, level, curve,
                                                 NormalInterpolation::BarycentricUnrounded, 4'000'000, &rep);
                row(sc, fmt::format("midpoint-{}", to_string(curve)), std::to_string(level), m,
                    std::chrono::duration<double>(clock::now() - t0).count(), rep.max_deviation_deg);
            }
        }
        for (UniformScheme s : {UniformScheme::Loop, UniformScheme::Sqrt3, UniformScheme::Butterfly}) {
            for (int level = 1; level <= 4; ++level) {
                const auto t0 = clock::now();
                const Mesh m = subdivide_uniform(sc.mesh, s, level);
                row(sc, std::string(to_string(s)), std::to_string(level), m,
                    std::chrono::duration<double>(clock::now() - t0).count(), nan);
            }
        }
        log_info(g, fmt::format("relief mesh subdivision-study: {} done", sc.name));
    }
    if (!c.csv.empty()) {
        AtomicOutput f(c.csv);
        {
            std::ofstream os(f.temp_path(), std::ios::binary);
            os << csv;
            if (!os.flush()) throw Error(c.csv + ": cannot write", ErrorKind::Output);
        }
        f.commit();
    }
    std::fputs(table.c_str(), stdout);
    return kExitOk;
}

Action setup_mesh(CLI::App& app, const GlobalOptions& g) {
    auto* mesh = app.add_subcommand("mesh", "Mesh operations: adaptive subdivision and its study");
    mesh->require_subcommand(1);

    auto sc = std::make_shared<SubdivideCli>();
    auto* sub = mesh->add_subcommand(
        "subdivide", "Refine a mesh where its barycentric normal field deviates from the flat mesh (or uniformly)");
    sub->add_option("input", sc->in, "Input mesh (.obj, .ply, .off, .stl)")->required();
    sub->add_option("output", sc->out, "Output mesh (.obj or .ply)")->required();
    add_real_option(sub, "--tolerance", sc->tolerance_deg,
                    "Largest angle in degrees between the normal field and the linear interpolation", 0, 180,
                    /*lower_open=*/true);
    sub->add_option("--measure", sc->measure, "Compared with: both (default), facet, shading");
    sub->add_option("--normals", sc->normals,
                    "Normal field for the criterion and new normals: " + normal_interpolation_names());
    sub->add_option("--curve", sc->curve, "Edge curve for new vertices: circular (default), pn, linear");
    add_count_option(sub, "--max-triangles", sc->max_triangles, "Triangle cap that stops runaway refinement", 1,
                     int64_t(1) << 32);
    add_real_option(sub, "--edge-texels", sc->edge_texels, "Also split edges longer than this many texels (needs --size)",
                    0, 1e9);
    sub->add_option_function<std::string>(
        "--size", [sc](const std::string& t) { sc->size = parse_size(t, "--size", 1, 65536); },
        "Bake resolution for --edge-texels: S or WxH");
    add_real_option(sub, "--edge-length", sc->edge_length, "Also split edges longer than this (object units)", 0,
                    1e30);
    sub->add_option("--uniform", sc->uniform, "Uniform subdivision instead: midpoint, loop, sqrt3, butterfly");
    add_count_option(sub, "--levels", sc->levels, "Levels for --uniform", 0, 8);
    sub->add_flag("--json", sc->json, "Print the report as JSON");

    auto st = std::make_shared<StudyCli>();
    auto* study = mesh->add_subcommand(
        "subdivision-study", "Adaptive vs uniform subdivision on the embedded sphere and torus: triangles vs error");
    study->add_option("--csv", st->csv, "Also write the table as CSV (for scripts/subdivision_chart.sh)");
    add_count_option(study, "--grid", st->grid, "Samples per triangle edge", 1, 64);

    return [mesh, sub, study, sc, st, &g]() -> int {
        if (!*mesh) return -1;
        if (*sub) return run_subdivide(g, *sc);
        if (*study) return run_study(g, *st);
        return -1;
    };
}

}  // namespace

RELIEF_REGISTER_COMMAND(mesh, 50, setup_mesh);

}  // namespace relief::cli
