#include <fmt/format.h>

#include "jobs/manifest.h"

#include "core/error.h"

#include <nlohmann/json.hpp>

#include <glob.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace relief::jobs {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr int kManifestVersion = 1;

// {path}, {name}, {stem}, {ext}, {dir} of the file a foreach entry matched; "{{" and "}}"
// are literal braces. An unknown placeholder is an error (a typo would otherwise name
// every output the same).
std::string substitute(const std::string& text, const std::map<std::string, std::string>& vars,
                       const std::string& where) {
    std::string out;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c == '{' && i + 1 < text.size() && text[i + 1] == '{') {
            out += '{';
            ++i;
        } else if (c == '}' && i + 1 < text.size() && text[i + 1] == '}') {
            out += '}';
            ++i;
        } else if (c == '{') {
            const std::size_t end = text.find('}', i);
            if (end == std::string::npos) throw Error(where + ": unclosed '{' in '" + text + "'", ErrorKind::Usage);
            const std::string name = text.substr(i + 1, end - i - 1);
            const auto it = vars.find(name);
            if (it == vars.end()) {
                if (vars.empty())
                    throw Error(fmt::format("{}: '{{{}}}' in '{}' needs a \"foreach\" pattern", where, name, text),
                                ErrorKind::Usage);
                throw Error(fmt::format("{}: unknown placeholder '{{{}}}' in '{}' (valid: {{path}}, {{name}}, "
                                        "{{stem}}, {{ext}}, {{dir}})", where, name, text),
                            ErrorKind::Usage);
            }
            out += it->second;
            i = end;
        } else {
            out += c;
        }
    }
    return out;
}

// A JSON value as option text: strings as they are, whole numbers without a fraction,
// other numbers as the shortest text that reads back exactly, booleans as true/false.
std::string value_text(const json& v, const std::string& where) {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_number_integer()) return std::to_string(v.get<long long>());
    if (v.is_number_unsigned()) return std::to_string(v.get<unsigned long long>());
    if (v.is_number_float()) return number_text(v.get<double>());
    throw Error(where + ": expected a string, number or boolean, got " + std::string(v.type_name()),
                ErrorKind::Usage);
}

std::string resolve(const std::string& base_dir, const std::string& p) {
    if (p.empty() || base_dir.empty() || fs::path(p).is_absolute()) return p;
    return (fs::path(base_dir) / p).lexically_normal().string();
}

std::vector<std::string> glob_files(const std::string& pattern, const std::string& where) {
    glob_t g{};
    // No GLOB_ERR: a folder that does not exist (or cannot be read) matches nothing, which
    // the manifest reports as a note, rather than failing the whole batch.
    const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
    std::vector<std::string> out;
    if (rc == 0)
        for (std::size_t i = 0; i < g.gl_pathc; ++i) {
            std::error_code ec;
            if (fs::is_regular_file(g.gl_pathv[i], ec)) out.emplace_back(g.gl_pathv[i]);
        }
    ::globfree(&g);
    if (rc == GLOB_ABORTED) throw Error(where + ": cannot read the folders of '" + pattern + "'");
    if (rc == GLOB_NOSPACE) throw Error(where + ": out of memory expanding '" + pattern + "'", ErrorKind::Internal);
    return out;  // glob() sorts its matches
}

// Applies one option from JSON to the job (with foreach substitution and path resolution).
void apply_value(AnyJob& job, const std::string& key, const json& value, const std::map<std::string, std::string>& vars,
                 const std::string& base_dir, const std::string& where) {
    const std::string at = fmt::format("{} \"{}\"", where, key);
    try {
        if (!option_type(job, key)) set_option(job, key, "");  // throws: unknown option, listing the valid ones
        const bool path = option_is_path(job, key);
        auto text_of = [&](const json& v) {
            std::string t = substitute(value_text(v, at), vars, at);
            return path ? resolve(base_dir, t) : t;
        };
        if (value.is_array()) {
            if (option_repeatable(job, key)) {
                clear_option(job, key);
                for (const json& v : value) set_option(job, key, text_of(v));
            } else if (option_type(job, key) == OptionType::List) {
                std::vector<std::string> items;
                for (const json& v : value) items.push_back(text_of(v));
                set_option(job, key, join_words(items, ","));
            } else {
                throw Error(at + ": takes one value, not a list", ErrorKind::Usage);
            }
        } else {
            if (option_repeatable(job, key)) clear_option(job, key);
            set_option(job, key, text_of(value));
        }
    } catch (const Error& e) {
        const std::string msg = e.what();
        throw Error(msg.rfind(where, 0) == 0 ? msg : where + ": " + msg, e.kind());
    }
}

}  // namespace

Manifest parse_manifest(const std::string& text, const std::string& name, const std::string& base_dir) {
    json root;
    try {
        root = json::parse(text, nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/true);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e999
        throw Error(fmt::format("{}: malformed JSON: {}", name, e.what()));
    }
    if (!root.is_object()) throw Error(name + ": a manifest is a JSON object with a \"jobs\" list");
    for (const auto& [k, v] : root.items())
        if (k != "relief-batch" && k != "defaults" && k != "jobs")
            throw Error(fmt::format("{}: unknown top-level key \"{}\" (valid: relief-batch, defaults, jobs)", name, k),
                        ErrorKind::Usage);
    if (root.contains("relief-batch") &&
        (!root["relief-batch"].is_number_integer() || root["relief-batch"].get<long long>() != kManifestVersion))
        throw Error(fmt::format("{}: \"relief-batch\" must be {} (the manifest format this relief reads)", name,
                                kManifestVersion),
                    ErrorKind::Usage);
    const json defaults = root.value("defaults", json::object());
    if (!defaults.is_object()) throw Error(name + ": \"defaults\" must be an object of job kinds", ErrorKind::Usage);
    for (const auto& [kind, opts] : defaults.items()) {
        (void)make_job(kind);  // throws on an unknown kind
        if (!opts.is_object())
            throw Error(fmt::format("{}: defaults \"{}\" must be an object of options", name, kind), ErrorKind::Usage);
    }
    if (!root.contains("jobs") || !root["jobs"].is_array())
        throw Error(name + ": needs a \"jobs\" list", ErrorKind::Usage);

    Manifest m;
    m.path = name;
    std::map<std::string, std::string> writer_of;  // output path -> job entry
    const json& entries = root["jobs"];
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const std::string where = fmt::format("{}: jobs[{}]", name, i);
        const json& e = entries[i];
        if (!e.is_object()) throw Error(where + ": a job is an object with a \"kind\"", ErrorKind::Usage);
        if (!e.contains("kind") || !e["kind"].is_string())
            throw Error(where + ": needs \"kind\" (bake or shade)", ErrorKind::Usage);
        const std::string kind = e["kind"].get<std::string>();
        AnyJob proto;
        try {
            proto = make_job(kind);
        } catch (const Error& err) {
            throw Error(where + ": " + err.what(), ErrorKind::Usage);
        }
        // One set of variables per job: a foreach entry's matches, or none.
        std::vector<std::map<std::string, std::string>> expansions;
        if (e.contains("foreach")) {
            std::vector<std::string> patterns;
            const json& f = e["foreach"];
            if (f.is_string()) patterns.push_back(f.get<std::string>());
            else if (f.is_array())
                for (const json& p : f) {
                    if (!p.is_string()) throw Error(where + ": \"foreach\" patterns are strings", ErrorKind::Usage);
                    patterns.push_back(p.get<std::string>());
                }
            else throw Error(where + ": \"foreach\" is a glob pattern or a list of them", ErrorKind::Usage);
            std::set<std::string> seen;
            for (const std::string& pattern : patterns) {
                const std::vector<std::string> files = glob_files(resolve(base_dir, pattern), where);
                if (files.empty()) m.notes.push_back(fmt::format("{}: \"foreach\" '{}' matched no file", where, pattern));
                for (const std::string& file : files) {
                    if (!seen.insert(file).second) continue;
                    const fs::path p(file);
                    expansions.push_back({{"path", file},
                                          {"name", p.filename().string()},
                                          {"stem", p.stem().string()},
                                          {"ext", p.extension().string()},
                                          {"dir", p.parent_path().string()}});
                }
            }
        } else {
            expansions.emplace_back();
        }
        for (const auto& vars : expansions) {
            const std::string entry = vars.empty() ? where : fmt::format("{} ({})", where, vars.at("path"));
            AnyJob job = proto;
            std::string first_output;  // as written (after substitution), for the job's id
            auto apply_all = [&](const json& opts) {
                for (const auto& [key, value] : opts.items()) {
                    if (key == "kind" || key == "foreach") continue;
                    apply_value(job, key, value, vars, base_dir, entry);
                    if (key == "output" && value.is_string())
                        first_output = substitute(value.get<std::string>(), vars, entry);
                }
            };
            if (defaults.contains(kind)) apply_all(defaults[kind]);
            apply_all(e);
            try {
                validate(job);
            } catch (const Error& err) {
                throw Error(entry + ": " + err.what(), err.kind());
            }
            for (const std::string& out : output_paths(job)) {
                const std::string canonical = fs::weakly_canonical(out).string();
                const auto [it, fresh] = writer_of.emplace(canonical, entry);
                if (!fresh)
                    throw Error(fmt::format("{}: writes {}, which {} writes too", entry, out, it->second),
                                ErrorKind::Usage);
            }
            m.jobs.push_back({kind + ":" + first_output, entry, std::move(job)});
        }
    }
    return m;
}

Manifest load_manifest(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(path + ": no such file");
    if (fs::is_directory(path, ec)) throw Error(path + ": is a directory, not a manifest");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open for reading");
    // A manifest is a few kilobytes; anything past 64 MB is not one.
    const auto size = fs::file_size(path, ec);
    if (!ec && size > (64u << 20)) throw Error(fmt::format("{}: {} bytes is too large for a manifest", path, size));
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error(path + ": read error");
    const fs::path p(path);
    return parse_manifest(text.str(), path, p.has_parent_path() ? p.parent_path().string() : std::string());
}

std::string example_manifest(const std::string& demo_dir) {
    const std::string d = demo_dir.empty() ? "" : demo_dir + "/";
    return fmt::format(R"({{
  "relief-batch": 1,
  "defaults": {{
    "bake": {{ "size": "512", "maps": ["normal", "object"], "padding": 8 }},
    "shade": {{ "size": "256", "ss": 2 }}
  }},
  "jobs": [
    {{ "kind": "bake", "low": "{0}sphere-low.obj", "high": "{0}sphere-high.ply",
      "output": "batch-out/sphere_n.png" }},
    {{ "kind": "bake", "low": "{0}bumpy-sphere-low.obj", "high": "{0}bumpy-sphere-high.ply",
      "output": "batch-out/bumpy-sphere_n.png", "samples": 2 }},
    {{ "kind": "bake", "low": "{0}torus-low.obj", "high": "{0}torus-high.ply",
      "output": "batch-out/torus_n.exr", "maps": "normal,cosine" }},
    {{ "kind": "bake", "foreach": "{0}*-height.png", "height": "{{path}}",
      "output": "batch-out/{{stem}}_n.png", "maps": "normal" }},
    {{ "kind": "shade", "mesh": "{0}bumpy-sphere-low.obj", "normal-map": "batch-out/bumpy-sphere_n.png",
      "output": "batch-out/bumpy-sphere_preview.png",
      "light": ["dir=-1,1,1", "view=0.3,0.2,1:intensity=0.4"] }},
    {{ "kind": "shade", "normal-map": "batch-out/plane-height_n.png", "output": "batch-out/plane-height_lit.png" }}
  ]
}}
)", d);
}

}  // namespace relief::jobs
