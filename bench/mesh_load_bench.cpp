// Loading speed of large real assets (issue 12): a generated sculpt-like high poly of
// 4,009,008 triangles (mesh/sculpt_asset.h, n = 578; RELIEF_BENCH_SCULPT_N overrides n for
// quick runs) written once per run as OBJ (positions, normals, "f v//vn") and as binary PLY
// into a temporary folder, then
//   BM_ReadFile       read() of the whole file into a 1 MiB buffer from the page cache: what
//                     `cat FILE > /dev/null` does, the "disk speed" reference;
//   BM_ParseObj/T     parse_obj on the text already in memory, T threads (1 = serial);
//   BM_LoadObj/T      load_mesh on the OBJ file: read + parse + checks, T threads;
//   BM_LoadPly/T      load_mesh on the binary PLY file, T threads.
// Every benchmark reports bytes/s of the file it reads, so serial and parallel, and PLY
// against the plain read, are ratios measured in the same run. The CPU column of the
// parsers is the whole process's (every thread), so on a machine too busy for a second
// thread to help the wall clock, CPU/2 against CPU/1 still shows what the parallel
// parse costs in extra work (its counting pass). Linked with the relief
// executable's memory policy (cli/huge_pages.cpp), as relief loads meshes.
#include "mesh/load.h"
#include "mesh/sculpt_asset.h"

#include <benchmark/benchmark.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace relief;
namespace fs = std::filesystem;

namespace {

// The asset files, written on first use and removed at exit.
class SculptFiles {
public:
    static const SculptFiles& get() {
        static const SculptFiles f;
        return f;
    }
    fs::path obj, ply;
    std::string obj_text;
    std::size_t triangles = 0;

    ~SculptFiles() {
        std::error_code ec;
        fs::remove_all(m_dir, ec);
    }

private:
    SculptFiles() {
        int n = 578;
        if (const char* e = std::getenv("RELIEF_BENCH_SCULPT_N")) n = std::max(1, std::atoi(e));
        std::string tmpl = (fs::temp_directory_path() / "relief-load-bench-XXXXXX").string();
        if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
        m_dir = tmpl;
        const Mesh m = make_creased_sculpt(n);
        triangles = m.triangle_count();
        obj = m_dir / "sculpt.obj";
        ply = m_dir / "sculpt.ply";
        write_obj(obj.string(), m);
        write_ply(ply.string(), m);
        std::ifstream in(obj, std::ios::binary);
        std::ostringstream s;
        s << in.rdbuf();
        obj_text = s.str();
    }
    fs::path m_dir;
};

void set_bytes(benchmark::State& state, std::uintmax_t bytes) {
    state.SetBytesProcessed(static_cast<int64_t>(bytes) * state.iterations());
}

void BM_ReadFile(benchmark::State& state) {
    const SculptFiles& f = SculptFiles::get();
    const fs::path& path = state.range(0) == 0 ? f.obj : f.ply;
    std::vector<char> buf(1 << 20);
    std::uintmax_t total = 0;
    for (auto _ : state) {
        const int fd = ::open(path.c_str(), O_RDONLY);
        if (fd < 0) { state.SkipWithError("open failed"); return; }
        ssize_t r;
        total = 0;
        while ((r = ::read(fd, buf.data(), buf.size())) > 0) total += static_cast<std::uintmax_t>(r);
        ::close(fd);
        benchmark::DoNotOptimize(buf.data());
    }
    set_bytes(state, total);
    state.SetLabel(state.range(0) == 0 ? "obj" : "ply");
}
BENCHMARK(BM_ReadFile)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ParseObj(benchmark::State& state) {
    const SculptFiles& f = SculptFiles::get();
    MeshLoadOptions o;
    o.nthreads = static_cast<int>(state.range(0));
    for (auto _ : state) {
        Mesh m = parse_obj(f.obj_text, f.obj.string(), o, nullptr);
        benchmark::DoNotOptimize(m.triangles.data());
    }
    set_bytes(state, f.obj_text.size());
    state.counters["triangles"] = static_cast<double>(f.triangles);
}
BENCHMARK(BM_ParseObj)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

void BM_Load(benchmark::State& state, bool ply) {
    const SculptFiles& f = SculptFiles::get();
    const fs::path& path = ply ? f.ply : f.obj;
    MeshLoadOptions o;
    o.nthreads = static_cast<int>(state.range(0));
    for (auto _ : state) {
        Mesh m = load_mesh(path.string(), o);
        benchmark::DoNotOptimize(m.triangles.data());
    }
    set_bytes(state, fs::file_size(path));
}
void BM_LoadObj(benchmark::State& state) { BM_Load(state, false); }
void BM_LoadPly(benchmark::State& state) { BM_Load(state, true); }
BENCHMARK(BM_LoadObj)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_LoadPly)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

}  // namespace
