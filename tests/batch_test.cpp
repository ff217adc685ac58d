// relief batch and the job layer: manifests, a batch of generated assets with bad ones among
// them, up-to-date skipping, the caches shared between jobs, shards, and the CLI front.
#include <fmt/format.h>

#include "core/error.h"
#include "core/image_io.h"
#include "jobs/batch.h"
#include "jobs/job_key.h"
#include "mesh/assets.h"
#include "mesh/load.h"
#include "tests/support/run_command.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <csignal>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

using namespace relief;
using namespace relief::jobs;
namespace fs = std::filesystem;

namespace {

struct BatchDir {
    fs::path path;
    BatchDir() {
        std::string tmpl = (fs::temp_directory_path() / "relief-batch-test-XXXXXX").string();
        if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
        path = tmpl;
    }
    ~BatchDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string operator/(const std::string& name) const { return (path / name).string(); }
};

std::string read_file(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void write_file(const std::string& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << text;
}

// Every temporary a write could leave: ".<stem>.tmp-<pid>-<n><ext>".
std::vector<std::string> temporaries_under(const fs::path& root) {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(root))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path().string());
    return out;
}

Image random_heights(int w, int h, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image img(w, h, 1);
    // Smooth noise: a few random sines, so the normal maps are not all the same.
    const float fx = 1 + 5 * u(rng), fy = 1 + 5 * u(rng), ph = 6.28f * u(rng);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.at(x, y) = 0.5f + 0.25f * std::sin(fx * 6.28f * x / w + ph) * std::cos(fy * 6.28f * y / h);
    return img;
}

// The generated asset set: height maps and low/high mesh pairs of a few sizes, and the bad
// ones a batch must survive.
struct AssetSet {
    std::vector<std::string> good_ids;
    std::map<std::string, std::string> bad_ids;  // id -> a word its failure reason must contain
    std::string manifest;
};

AssetSet make_assets(const BatchDir& dir, int heights, int meshes) {
    AssetSet a;
    fs::create_directories(dir.path / "in");
    nlohmann::json jobs = nlohmann::json::array();
    for (int i = 0; i < heights; ++i) {
        const int side = 48 + 16 * (i % 3);
        ImageWriteOptions w;
        w.pixel_type = PixelType::UInt16;
        write_image(dir / fmt::format("in/h{:02}.png", i), random_heights(side, side, 100 + i), w);
    }
    jobs.push_back({{"kind", "bake"}, {"foreach", "in/h*.png"}, {"height", "{path}"}, {"output", "out/{stem}_n.png"},
                    {"scale", 4}});
    for (int i = 0; i < heights; ++i) a.good_ids.push_back(fmt::format("bake:out/h{:02}_n.png", i));
    for (int i = 0; i < meshes; ++i) {
        Mesh low = make_uv_sphere(10 + 2 * (i % 3), 6 + (i % 2));
        Mesh high = make_cube_sphere(8 + 4 * (i % 3));
        displace_onto(high, BumpySphere(0.02 + 0.005 * (i % 4), 6.0 + i % 5));
        write_obj(dir / fmt::format("in/m{:02}-low.obj", i), low);
        write_ply(dir / fmt::format("in/m{:02}-high.ply", i), high);
        jobs.push_back({{"kind", "bake"},
                        {"low", fmt::format("in/m{:02}-low.obj", i)},
                        {"high", fmt::format("in/m{:02}-high.ply", i)},
                        {"output", fmt::format("out/m{:02}_n.{}", i, i % 4 == 3 ? "exr" : "png")},
                        {"maps", i % 2 ? "normal,object" : "normal"}});
        a.good_ids.push_back(fmt::format("bake:out/m{:02}_n.{}", i, i % 4 == 3 ? "exr" : "png"));
    }
    // The bad ones (about 10 %).
    const std::string png = read_file(dir / "in/h00.png");
    write_file(dir / "in/bad-truncated.png", png.substr(0, png.size() / 2));
    write_file(dir / "in/bad-garbage.png", std::string("\x89PNG\r\n\x1a\n this is not a png at all", 32));
    write_file(dir / "in/bad-low.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n");  // vt index 2 missing
    write_file(dir / "blocker", "a file where a folder should be\n");
    jobs.push_back({{"kind", "bake"}, {"height", "in/bad-truncated.png"}, {"output", "out/bad-truncated_n.png"}});
    a.bad_ids["bake:out/bad-truncated_n.png"] = "bad-truncated.png";
    jobs.push_back({{"kind", "bake"}, {"height", "in/bad-garbage.png"}, {"output", "out/bad-garbage_n.png"}});
    a.bad_ids["bake:out/bad-garbage_n.png"] = "bad-garbage.png";
    jobs.push_back({{"kind", "bake"}, {"low", "in/bad-low.obj"}, {"high", "in/m00-high.ply"},
                    {"output", "out/bad-low_n.png"}});
    a.bad_ids["bake:out/bad-low_n.png"] = "bad-low.obj";
    jobs.push_back({{"kind", "bake"}, {"low", "in/m01-low.obj"}, {"high", "in/missing-high.ply"},
                    {"output", "out/missing_n.png"}});
    a.bad_ids["bake:out/missing_n.png"] = "missing-high.ply";
    jobs.push_back({{"kind", "bake"}, {"height", "in/h01.png"}, {"output", "blocker/unwritable_n.png"}});
    a.bad_ids["bake:blocker/unwritable_n.png"] = "blocker";
    // A preview that reads a good bake's output, and one that reads a bad one's.
    jobs.push_back({{"kind", "shade"}, {"normal-map", "out/h02_n.png"}, {"output", "out/h02_lit.png"}});
    a.good_ids.push_back("shade:out/h02_lit.png");
    jobs.push_back({{"kind", "shade"}, {"normal-map", "out/bad-garbage_n.png"}, {"output", "out/bad_lit.png"}});
    a.bad_ids["shade:out/bad_lit.png"] = "bad-garbage_n.png";
    nlohmann::json m = {{"relief-batch", 1},
                        {"defaults", {{"bake", {{"size", "64"}, {"padding", 4}}}, {"shade", {{"size", "32"}}}}},
                        {"jobs", jobs}};
    a.manifest = dir / "batch.json";
    write_file(a.manifest, m.dump(2));
    return a;
}

}  // namespace

TEST(Batch, ManifestErrorsNameTheEntryAndTheProblem) {
    struct Case {
        std::string text, message;
        ErrorKind kind;
    };
    const std::vector<Case> cases = {
        {"{", "malformed JSON", ErrorKind::Input},
        {"[]", "JSON object", ErrorKind::Input},
        {R"({"jobs": {}})", "needs a \"jobs\" list", ErrorKind::Usage},
        {R"({"relief-batch": 2, "jobs": []})", "\"relief-batch\" must be 1", ErrorKind::Usage},
        {R"({"jobs": [], "colour": 1})", "unknown top-level key \"colour\"", ErrorKind::Usage},
        {R"({"jobs": [{"kind": "paint"}]})", "jobs[0]: unknown job kind 'paint' (valid: bake, shade)",
         ErrorKind::Usage},
        {R"({"jobs": [{"output": "a.png"}]})", "jobs[0]: needs \"kind\"", ErrorKind::Usage},
        {R"({"jobs": [{"kind": "bake", "hieght": "h.png", "output": "a.png"}]})",
         "unknown bake option 'hieght' (valid: low, high, height", ErrorKind::Usage},
        {R"({"jobs": [{"kind": "bake", "height": "h.png", "output": "a.png", "size": 64.7}]})",
         "jobs[0]: --size '64.7': expected W or WxH", ErrorKind::Usage},
        {R"({"jobs": [{"kind": "bake", "height": "h.png", "output": "a.png", "samples": "nan"}]})",
         "--samples 'nan': expected a whole number", ErrorKind::Usage},
        {R"({"jobs": [{"kind": "bake", "height": "h.png", "output": "a.png", "extrusion": "inf"}]})",
         "--extrusion 'inf': expected a finite number", ErrorKind::Usage},
        {R"({"jobs": [{"kind": "bake", "height": "h.png", "output": "a.png", "size": [64]}]})",
         "takes one value, not a list", ErrorKind::Usage},
        {R"({"jobs": [{"kind": "bake", "height": "h.png"}]})", "-o OUT is required", ErrorKind::Usage},
        {R"({"jobs": [{"kind": "bake", "height": "h.png", "output": "a.png"},
                      {"kind": "bake", "height": "g.png", "output": "a.png"}]})",
         "jobs[1]: writes a.png, which", ErrorKind::Usage},
        {R"({"jobs": [{"kind": "bake", "height": "h.png", "output": "{stem}.png"}]})", "needs a \"foreach\"",
         ErrorKind::Usage},
        {R"({"jobs": [{"kind": "shade", "normal-map": "n.png", "output": "a.png", "wrap": "mirror"}]})",
         "--wrap 'mirror': unknown value (valid: repeat, clamp)", ErrorKind::Usage},
    };
    for (const auto& c : cases) {
        try {
            (void)parse_manifest(c.text, "m.json", "");
            ADD_FAILURE() << "accepted: " << c.text;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what() << "\n  for " << c.text;
            EXPECT_NE(std::string(e.what()).find("m.json"), std::string::npos) << e.what();
            EXPECT_EQ(e.kind(), c.kind) << e.what();
        }
    }
}

TEST(Batch, ManifestExpandsForeachDefaultsAndPaths) {
    BatchDir dir;
    fs::create_directories(dir.path / "maps");
    for (const char* n : {"b.png", "a.png", "c.tif"}) write_file(dir / (std::string("maps/") + n), "x");
    const Manifest m = parse_manifest(R"({
        "defaults": {"bake": {"size": "32x16", "maps": ["normal", "cosine"]}},
        "jobs": [
          {"kind": "bake", "foreach": "maps/*.png", "height": "{path}", "output": "out/{stem}{{x}}{ext}",
           "samples": 2},
          {"kind": "bake", "foreach": "nothing/*.png", "height": "{path}", "output": "o/{stem}.png"},
          {"kind": "shade", "normal-map": "out/a{{x}}.png", "output": "p.png", "light": ["dir=0,0,1", "dir=1,0,1"]}
        ]})",
                                      "m.json", dir.path.string());
    ASSERT_EQ(m.jobs.size(), 3u);  // a.png, b.png (sorted), the shade job
    const auto& a = std::get<BakeJob>(m.jobs[0].job);
    EXPECT_EQ(m.jobs[0].id, "bake:out/a{x}.png");
    EXPECT_EQ(a.height, (dir.path / "maps/a.png").string());
    EXPECT_EQ(a.output, (dir.path / "out/a{x}.png").string());
    ASSERT_TRUE(a.size.has_value());
    EXPECT_EQ(a.size->first, 32);
    EXPECT_EQ(a.size->second, 16);
    EXPECT_EQ(a.samples, 2);
    EXPECT_EQ(a.maps, (std::vector<BakeMap>{BakeMap::Normal, BakeMap::Cosine}));
    EXPECT_EQ(std::get<BakeJob>(m.jobs[1].job).height, (dir.path / "maps/b.png").string());
    const auto& s = std::get<ShadeJob>(m.jobs[2].job);
    EXPECT_EQ(s.lights, (std::vector<std::string>{"dir=0,0,1", "dir=1,0,1"}));
    ASSERT_EQ(m.notes.size(), 1u);
    EXPECT_NE(m.notes[0].find("matched no file"), std::string::npos);
}

TEST(Batch, JobKeyFollowsContentAndOptionsNotOutputPathsOrDates) {
    BatchDir dir;
    ImageWriteOptions w;
    write_image(dir / "h.png", random_heights(16, 16, 1), w);
    BakeJob j;
    j.height = dir / "h.png";
    j.output = dir / "a.png";
    const std::string k0 = job_key(j);
    EXPECT_EQ(k0.size(), 32u);
    BakeJob moved = j;
    moved.output = dir / "elsewhere.png";
    EXPECT_EQ(job_key(moved), k0);  // where a file goes does not change its bytes
    fs::last_write_time(j.height, fs::last_write_time(j.height) + std::chrono::hours(1));
    EXPECT_EQ(job_key(j), k0);  // a touched but unchanged input is the same input
    BakeJob other = j;
    other.samples = 2;
    EXPECT_NE(job_key(other), k0);
    write_image(dir / "h.png", random_heights(16, 16, 2), w);
    EXPECT_NE(job_key(j), k0);
}

// The issue's batch: ~50 generated assets with about 10 % bad ones, run through the binary.
TEST(Batch, GeneratedAssetsGoodOnesMatchSingleBakesBadOnesFailAlone) {
    BatchDir dir;
    const AssetSet a = make_assets(dir, 22, 28);
    ASSERT_GE(a.good_ids.size() + a.bad_ids.size(), 50u);
    const auto [rc, text] =
        tests::run_relief("-j 2 batch '" + a.manifest + "' --report '" + (dir / "report.json") + "'");
    EXPECT_EQ(rc, 3) << text;  // the first failure in manifest order is a bad input
    const auto report = nlohmann::json::parse(read_file(dir / "report.json"));
    std::map<std::string, nlohmann::json> by_id;
    for (const auto& j : report["jobs"]) by_id[j["id"].get<std::string>()] = j;
    for (const auto& id : a.good_ids) {
        ASSERT_TRUE(by_id.count(id)) << id;
        EXPECT_EQ(by_id[id]["status"], "done") << id << ": " << by_id[id]["reason"];
        for (const auto& out : by_id[id]["outputs"]) EXPECT_TRUE(fs::exists(out.get<std::string>())) << out;
    }
    for (const auto& [id, word] : a.bad_ids) {
        ASSERT_TRUE(by_id.count(id)) << id;
        EXPECT_NE(by_id[id]["status"], "done") << id;
        const std::string reason = by_id[id]["reason"].get<std::string>();
        EXPECT_NE(reason.find(word), std::string::npos) << id << ": " << reason;
        for (const auto& out : by_id[id]["outputs"]) EXPECT_FALSE(fs::exists(out.get<std::string>())) << out;
    }
    EXPECT_EQ(report["counts"]["failed"].get<int>() + report["counts"]["not_run"].get<int>(), int(a.bad_ids.size()));
    EXPECT_TRUE(temporaries_under(dir.path).empty());

    // Every good bake's files are byte-identical to the same job run alone (in-process, the
    // code path of `relief bake`), written elsewhere.
    const Manifest m = load_manifest(a.manifest);
    int compared = 0;
    for (const BatchJob& bj : m.jobs) {
        if (a.bad_ids.count(bj.id) || !std::holds_alternative<BakeJob>(bj.job)) continue;
        BakeJob single = std::get<BakeJob>(bj.job);
        const std::vector<std::string> batch_outputs = output_paths(single);
        single.output = dir / fmt::format("single/{}{}", compared, fs::path(single.output).extension().string());
        fs::create_directories(dir.path / "single");
        JobContext ctx;
        ctx.job_key = job_key(single);
        (void)run(single, ctx);
        const std::vector<std::string> single_outputs = output_paths(single);
        ASSERT_EQ(single_outputs.size(), batch_outputs.size());
        for (std::size_t i = 0; i < single_outputs.size(); ++i)
            EXPECT_TRUE(read_file(single_outputs[i]) == read_file(batch_outputs[i]))
                << batch_outputs[i] << " differs from the single bake " << single_outputs[i];
        ++compared;
    }
    EXPECT_EQ(compared, 50);
    // And two of them through the command line itself.
    for (const std::string id : {"bake:out/h03_n.png", "bake:out/m05_n.png"}) {
        const auto& bj = *std::find_if(m.jobs.begin(), m.jobs.end(), [&](const BatchJob& b) { return b.id == id; });
        const BakeJob& b = std::get<BakeJob>(bj.job);
        const std::string out = dir / "cli.png";
        const std::string args = b.height.empty()
                                     ? fmt::format("bake '{}' --high '{}' --size 64 --padding 4 --maps {} -o '{}'",
                                                   b.low, b.high.front(), b.maps.size() > 1 ? "normal,object" : "normal", out)
                                     : fmt::format("bake --height '{}' --size 64 --padding 4 --scale 4 -o '{}'",
                                                   b.height, out);
        const auto [brc, btext] = tests::run_relief("-q " + args);
        ASSERT_EQ(brc, 0) << btext;
        EXPECT_TRUE(read_file(out) == read_file(b.output)) << id << " differs from relief " << args;
    }
}

TEST(Batch, SecondRunSkipsAndOnlyChangedJobsRunAgain) {
    BatchDir dir;
    const AssetSet a = make_assets(dir, 6, 4);
    BatchOptions o;
    const Manifest m = load_manifest(a.manifest);
    const BatchReport first = run_batch(m, o);
    EXPECT_EQ(first.count(JobStatus::Done), int(a.good_ids.size()));

    const BatchReport second = run_batch(m, o);
    EXPECT_EQ(second.count(JobStatus::Done), 0);
    EXPECT_EQ(second.count(JobStatus::Skipped), int(a.good_ids.size()));
    for (const auto& j : second.jobs)
        if (j.status == JobStatus::Skipped) {
            EXPECT_EQ(j.reason, "up to date");
        }

    // A changed input redoes its job and the preview that reads that job's output.
    ImageWriteOptions w;
    w.pixel_type = PixelType::UInt16;
    write_image(dir / "in/h02.png", random_heights(48, 48, 999), w);
    const BatchReport third = run_batch(m, o);
    std::set<std::string> ran;
    for (const auto& j : third.jobs)
        if (j.status == JobStatus::Done) ran.insert(j.id);
    EXPECT_EQ(ran, (std::set<std::string>{"bake:out/h02_n.png", "shade:out/h02_lit.png"}));

    // A changed option in the manifest redoes only the job it belongs to.
    std::string text = read_file(a.manifest);
    const std::string from = "\"output\": \"out/m01_n.png\"";
    ASSERT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), from + ", \"samples\": 2");
    write_file(a.manifest, text);
    const BatchReport fourth = run_batch(load_manifest(a.manifest), o);
    ran.clear();
    for (const auto& j : fourth.jobs)
        if (j.status == JobStatus::Done) ran.insert(j.id);
    EXPECT_EQ(ran, (std::set<std::string>{"bake:out/m01_n.png"}));

    // --dry-run says what would run and why, and writes nothing.
    BatchOptions dry;
    dry.dry_run = true;
    dry.force = true;
    const auto before = fs::last_write_time(dir / "out/m00_n.png");
    const BatchReport fifth = run_batch(load_manifest(a.manifest), dry);
    EXPECT_EQ(fifth.count(JobStatus::Done), 0);
    EXPECT_EQ(fifth.count(JobStatus::NotRun), int(fifth.jobs.size()) - fifth.count(JobStatus::Failed));
    EXPECT_EQ(fs::last_write_time(dir / "out/m00_n.png"), before);
}

TEST(Batch, JobsThatReadEachOthersOutputsInACircleAreReportedNotRun) {
    BatchDir dir;
    ImageWriteOptions w;
    write_image(dir / "h.png", random_heights(16, 16, 3), w);
    write_file(dir / "m.json", R"({"jobs": [
        {"kind": "shade", "normal-map": "b.png", "output": "a.png"},
        {"kind": "shade", "normal-map": "a.png", "output": "b.png"},
        {"kind": "bake", "height": "h.png", "output": "n.png"}]})");
    const BatchReport r = run_batch(load_manifest(dir / "m.json"), BatchOptions{});
    ASSERT_EQ(r.jobs.size(), 3u);
    EXPECT_EQ(r.jobs[0].status, JobStatus::NotRun);
    EXPECT_NE(r.jobs[0].reason.find("cycle"), std::string::npos) << r.jobs[0].reason;
    EXPECT_EQ(r.jobs[1].status, JobStatus::NotRun);
    EXPECT_EQ(r.jobs[2].status, JobStatus::Done);  // the others still run
}

TEST(Batch, HighPolyItsBvhAndTheColourConfigAreLoadedOncePerBatch) {
    BatchDir dir;
    Mesh high = make_cube_sphere(12);
    displace_onto(high, BumpySphere(0.03, 7.0));
    write_ply(dir / "high.ply", high);
    nlohmann::json jobs = nlohmann::json::array();
    for (int i = 0; i < 4; ++i) {
        write_obj(dir / fmt::format("low{}.obj", i), make_uv_sphere(8 + 2 * i, 6));
        jobs.push_back({{"kind", "bake"}, {"low", fmt::format("low{}.obj", i)}, {"high", "high.ply"},
                        {"output", fmt::format("o{}.png", i)}, {"size", "32"}});
        jobs.push_back({{"kind", "shade"}, {"mesh", fmt::format("low{}.obj", i)}, {"normal-map", fmt::format("o{}.png", i)},
                        {"output", fmt::format("p{}.png", i)}, {"size", "24"}, {"ss", 1}});
    }
    write_file(dir / "m.json", nlohmann::json{{"jobs", jobs}}.dump());
    BatchOptions o;
    o.threads = 2;
    const BatchReport r = run_batch(load_manifest(dir / "m.json"), o);
    ASSERT_EQ(r.count(JobStatus::Done), 8) << report_summary(r);
    EXPECT_EQ(r.cache.mesh_loads, 5);   // four lows, one high
    EXPECT_EQ(r.cache.mesh_hits, 3 + 4);  // the high three more times, each low again for its preview
    EXPECT_EQ(r.cache.colour_loads, 1);   // one OpenColorIO config for the four previews
    EXPECT_EQ(r.cache.colour_hits, 3);
    EXPECT_EQ(r.cache.scene_builds, 1);
    EXPECT_EQ(r.cache.scene_hits, 3);
}

TEST(Batch, ShardsPartitionTheJobsStablyAndKeepDependentsTogether) {
    BatchDir dir;
    const AssetSet a = make_assets(dir, 10, 6);
    const Manifest m = load_manifest(a.manifest);
    const std::vector<int> shards = shard_of_jobs(m, 4);
    std::map<std::string, int> shard_of;
    for (std::size_t i = 0; i < m.jobs.size(); ++i) shard_of[m.jobs[i].id] = shards[i];
    EXPECT_EQ(shard_of["shade:out/h02_lit.png"], shard_of["bake:out/h02_n.png"]);  // reads its output
    std::set<int> used(shards.begin(), shards.end());
    EXPECT_GE(used.size(), 3u);  // 20 jobs over 4 shards
    // Adding a job moves no other job.
    std::string text = read_file(a.manifest);
    text.replace(text.rfind(']'), 1, R"(, {"kind": "bake", "height": "in/h00.png", "output": "extra.png"}])");
    write_file(dir / "more.json", text);
    const Manifest more = load_manifest(dir / "more.json");
    const std::vector<int> more_shards = shard_of_jobs(more, 4);
    for (std::size_t i = 0; i < more.jobs.size(); ++i)
        if (shard_of.count(more.jobs[i].id)) {
            EXPECT_EQ(more_shards[i], shard_of[more.jobs[i].id]) << more.jobs[i].id;
        }
    EXPECT_THROW(parse_shard("4/4"), Error);
    EXPECT_THROW(parse_shard("1/0"), Error);
    EXPECT_THROW(parse_shard("x"), Error);
    EXPECT_EQ(parse_shard("3/4"), (std::pair<int, int>{3, 4}));

    // Four shards' reports merge into the whole; a missing shard is an error.
    std::vector<std::string> reports;
    for (int i = 0; i < 4; ++i) {
        BatchOptions o;
        o.shard_index = i;
        o.shard_count = 4;
        const BatchReport r = run_batch(m, o);
        reports.push_back(dir / fmt::format("r{}.json", i));
        write_file(reports.back(), report_json(r));
    }
    const BatchReport merged = merge_reports(reports);
    EXPECT_EQ(int(merged.jobs.size()), int(m.jobs.size()));
    EXPECT_EQ(merged.count(JobStatus::Done), int(a.good_ids.size()));
    reports.pop_back();
    EXPECT_THROW(merge_reports(reports), Error);
}

TEST(Batch, CommandLineExampleDescribeAndUsage) {
    BatchDir dir;
    // --example runs on relief demo's files, as it says.
    auto [rc, text] = tests::run_relief("-q demo -o '" + (dir / "relief-demo") + "'");
    ASSERT_EQ(rc, 0) << text;
    std::tie(rc, text) = tests::run_command("cd '" + dir.path.string() + "' && " + tests::relief_exe() +
                                            " batch --example > m.json && " + tests::relief_exe() +
                                            " -q batch m.json --report r.json");
    EXPECT_EQ(rc, 0) << text;
    const auto report = nlohmann::json::parse(read_file(dir / "r.json"));
    EXPECT_EQ(report["counts"]["done"], 6);
    EXPECT_EQ(report["counts"]["failed"], 0);
    std::tie(rc, text) = tests::run_command("cd '" + dir.path.string() + "' && " + tests::relief_exe() +
                                                " batch m.json --json",
                                            tests::Capture::Both);
    EXPECT_EQ(rc, 0) << text;
    EXPECT_NE(text.find("\"event\":\"summary\""), std::string::npos) << text;
    EXPECT_NE(text.find("\"skipped\":6"), std::string::npos) << text;

    // describe: the job kinds' tables as JSON.
    std::tie(rc, text) = tests::run_relief("describe", tests::Capture::Both);
    ASSERT_EQ(rc, 0) << text;
    const auto d = nlohmann::json::parse(text);
    std::set<std::string> bake_options;
    for (const auto& o : d["job_kinds"]["bake"]) bake_options.insert(o["name"].get<std::string>());
    EXPECT_EQ(bake_options.size(), bake_job_options().size());
    for (const auto& o : d["job_kinds"]["bake"])
        if (o["name"] == "samples") {
            EXPECT_EQ(o["default"], "1");
            EXPECT_EQ(o["type"], "integer");
        }
    EXPECT_TRUE(d["commands"].contains("batch"));
    EXPECT_TRUE(d["commands"].contains("compare"));

    std::tie(rc, text) = tests::run_relief("batch");
    EXPECT_EQ(rc, 2) << text;
    std::tie(rc, text) = tests::run_relief("batch '" + (dir / "nope.json") + "'");
    EXPECT_EQ(rc, 3) << text;
    EXPECT_NE(text.find("nope.json: no such file"), std::string::npos) << text;
    std::tie(rc, text) = tests::run_relief("batch '" + (dir / "m.json") + "' --shard 9/4");
    EXPECT_EQ(rc, 2) << text;
}

namespace {

// Starts `relief -j 1 batch m.json` in `dir` as a child process; returns its pid.
pid_t spawn_batch(const fs::path& dir) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        if (::chdir(dir.c_str()) != 0) ::_exit(127);
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1);
        ::dup2(null, 2);
        ::execl(RELIEF_BINARY, RELIEF_BINARY, "-q", "-j", "1", "batch", "m.json", static_cast<char*>(nullptr));
        ::_exit(127);
    }
    return pid;
}

std::map<std::string, std::string> files_under(const fs::path& root) {
    std::map<std::string, std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(root))
        if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = read_file(e.path().string());
    return out;
}

}  // namespace

// kill -9 and Ctrl-C in the middle of a batch, then a second run: the same files, byte for
// byte, as a run that was never interrupted, and no temporary left anywhere.
TEST(BatchInterrupt, KilledOrInterruptedThenRerunGivesTheUninterruptedFiles) {
    BatchDir dir;
    const fs::path ref = dir.path / "ref", work = dir.path / "work";
    fs::create_directories(ref / "in");
    ImageWriteOptions w;
    w.pixel_type = PixelType::UInt16;
    for (int i = 0; i < 16; ++i) write_image((ref / fmt::format("in/h{:02}.png", i)).string(), random_heights(256, 256, i), w);
    write_file((ref / "m.json").string(), R"({"jobs": [{"kind": "bake", "foreach": "in/*.png", "height": "{path}",
        "output": "out/{stem}_n.png", "maps": "normal,cosine", "size": "512"}]})");
    fs::copy(ref, work, fs::copy_options::recursive);
    auto [rc, text] = tests::run_command("cd '" + ref.string() + "' && " + tests::relief_exe() + " -q batch m.json");
    ASSERT_EQ(rc, 0) << text;
    const auto expected = files_under(ref / "out");
    ASSERT_EQ(expected.size(), 32u);

    for (const int sig : {SIGKILL, SIGINT, SIGTERM}) {
        fs::remove_all(work / "out");
        const pid_t pid = spawn_batch(work);
        ASSERT_GT(pid, 0);
        // Stop it once a few jobs are done (it has many more to go).
        for (int t = 0; t < 400; ++t) {
            std::error_code ec;
            int n = 0;
            if (fs::exists(work / "out", ec))
                for (const auto& e : fs::directory_iterator(work / "out", ec)) n += e.path().extension() == ".png";
            if (n >= 4) break;
            ::usleep(25000);
        }
        ASSERT_EQ(::kill(pid, sig), 0);
        int status = 0;
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        if (sig == SIGKILL) {
            EXPECT_TRUE(WIFSIGNALED(status));
        } else {
            ASSERT_TRUE(WIFEXITED(status)) << "signal " << sig;
            EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
            EXPECT_TRUE(temporaries_under(work).empty()) << "after signal " << sig << ": " << temporaries_under(work)[0];
        }
        const auto partial = files_under(work / "out");
        EXPECT_LT(partial.size(), expected.size()) << "the batch finished before signal " << sig;
        std::tie(rc, text) = tests::run_command("cd '" + work.string() + "' && " + tests::relief_exe() + " -q batch m.json");
        ASSERT_EQ(rc, 0) << text;
        EXPECT_TRUE(temporaries_under(work).empty()) << "after the rerun following signal " << sig;
        const auto got = files_under(work / "out");
        EXPECT_EQ(got.size(), expected.size());
        for (const auto& [name, bytes] : expected) EXPECT_TRUE(got.count(name) && got.at(name) == bytes) << name;
    }
}
