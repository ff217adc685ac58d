// OBJ reader: the text is cut at line boundaries into chunks that are parsed in parallel
// (oneTBB through core/parallel.h) and merged in file order. A first parallel pass counts
// each chunk's vertices, texture coordinates, normals and triangles, so the mesh's arrays
// are allocated once at their final size and every chunk writes straight into its own slice
// of them (no per-chunk copies, no concatenation). A chunk knows nothing of the chunks
// before it, so what depends on them is settled in the merge: line numbers (chunk-local,
// offset by the lines before), relative (negative) indices (resolved against the counts
// before the chunk), the object, group and material a chunk's first faces inherit, and
// which error comes first. One chunk (one thread, or a small file) is parsed in a single
// pass into growable arrays. Either way the output (arrays, names, warnings, error messages
// and their line numbers) does not depend on the cut; tests/obj_parallel_test.cpp checks
// that with one chunk per line.
//
// Per-corner UV and normal indices are kept, so seams and hard edges survive; polygons are
// fan-triangulated with each corner's own UV and normal.
#include <fmt/format.h>

#include "core/error.h"
#include "core/memory_budget.h"
#include "core/parallel.h"
#include "mesh/load.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>
#include <string_view>
#include <unordered_map>

namespace relief {
namespace {

constexpr std::size_t kMaxWarnings = 20;

// Corner indices while parsing (Tri entries of a chunk):
//   0 .. kMaxAbsolute        a positive index as written, made 0-based (absolute);
//   kRelative | (r + kBias)  a negative index, r = its position relative to the chunk's
//                            first element (r < 0: in an earlier chunk), |r| <= kBias;
//   kDeferred                anything larger, kept in Chunk::deferred;
//   kAbsent                  no texture / normal index on this corner.
// After the merge every entry is a 0-based absolute index (or kAbsent; kDeferred for an
// index too large to be valid, which the range check reports).
constexpr uint32_t kAbsent = UINT32_MAX;
constexpr uint32_t kDeferred = UINT32_MAX - 1;
constexpr uint32_t kRelative = 0x80000000u;
constexpr int64_t kBias = 0x3fffffff;
constexpr uint32_t kMaxAbsolute = kRelative - 1;
constexpr uint32_t kMaxDirect = UINT32_MAX - 2;  // largest index a merged Tri entry holds

// Object, group and material: the three per-triangle name tables.
constexpr int kObject = 0, kGroup = 1, kMaterial = 2;
constexpr uint32_t kInherited = UINT32_MAX;  // a chunk's faces before its first o / g / usemtl

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// A position in a chunk's text. Lines end at '\n' (a '\r' before it is white space);
// `end` is the end of the chunk, so nothing needs the line's end found in advance.
struct Cursor {
    const char* p;
    const char* end;
    void skip_space() { while (p < end && is_space(*p)) ++p; }
    bool at_eol() { skip_space(); return p >= end || *p == '\n'; }
    std::string_view word() {
        skip_space();
        const char* s = p;
        while (p < end && !is_space(*p) && *p != '\n') ++p;
        return {s, static_cast<std::size_t>(p - s)};
    }
    const char* line_end() const {
        if (p >= end) return end;
        const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
        return nl ? nl : end;
    }
    // The rest of the line without surrounding white space (o / g / usemtl names).
    std::string_view rest() {
        skip_space();
        const char* e = line_end();
        const char* b = p;
        p = e;
        while (e > b && is_space(e[-1])) --e;
        return {b, static_cast<std::size_t>(e - b)};
    }
    // Past the end of the current line (whatever is left on it is ignored).
    void next_line() {
        skip_space();
        if (p < end && *p == '\n') { ++p; return; }
        const char* e = line_end();
        p = e < end ? e + 1 : end;
    }
};

// std::from_chars for a long long, with a fast path for the short digit strings of face
// corners: the same accepted syntax ('-'? digits) and the same result; long digit strings
// (possible overflow) go to from_chars itself.
inline std::from_chars_result parse_index(const char* p, const char* end, long long& out) {
    const char* s = p;
    const bool neg = s < end && *s == '-';
    if (neg) ++s;
    const char* d = s;
    long long v = 0;
    while (d < end && d - s < 18 && static_cast<unsigned char>(*d - '0') < 10) v = v * 10 + (*d++ - '0');
    if (d == s || (d < end && static_cast<unsigned char>(*d - '0') < 10)) return std::from_chars(p, end, out);
    out = neg ? -v : v;
    return {d, std::errc()};
}

// Statements relief accepts and ignores (o, g and usemtl are read for the name tables).
bool is_ignored_statement(std::string_view k) {
    static constexpr std::string_view kIgnored[] = {
        "s", "mtllib", "vp", "l", "p", "cstype", "deg", "bmat", "step",
        "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con", "mg",
        "bevel", "c_interp", "d_interp", "lod", "shadow_obj", "trace_obj", "ctech", "stech",
        "maplib", "usemap", "call", "csh"};
    for (auto w : kIgnored)
        if (k == w) return true;
    return false;
}

// A run of consecutive triangles with the same name: from first_tri (chunk-local) on.
struct NameRun {
    uint32_t first_tri;
    uint32_t name;  // chunk-local name index, or kInherited
};

// Where a chunk writes one kind of element: a growable array of its own (the single-chunk
// parse), or its exact slice of the mesh's final array (chunks parsed in parallel after the
// counting pass; a write past the slice would be a counting bug, reported as internal).
template <class T>
struct Sink {
    std::vector<T> own;
    T* first = nullptr;
    T* cur = nullptr;
    T* last = nullptr;
    bool slice = false;

    void attach(std::vector<T>& all, std::size_t offset, std::size_t count) {
        slice = true;
        first = cur = all.data() + offset;
        last = first + count;
    }
    std::size_t size() const { return slice ? static_cast<std::size_t>(cur - first) : own.size(); }
    void reserve(std::size_t n) { if (!slice) own.reserve(n); }
    void push(const T& x) {
        if (!slice) {
            own.push_back(x);
        } else {
            if (cur == last) throw Error("OBJ reader: a chunk holds more elements than counted", ErrorKind::Internal);
            *cur++ = x;
        }
    }
};

// A corner written with a texture or normal index (the first one, where its array is not kept).
struct FirstIndex {
    std::size_t tri;
    int corner;
    long long written;  // as in the file
};

// The texture or normal indices of a chunk's triangles. Meshes without UVs (or normals)
// are common, so these arrays are only kept once some corner has such an index: until
// then a single chunk counts its all-absent triangles (filled in if an index appears),
// and with several chunks a file without a single vt (vn) line keeps no array at all, only
// the first corner that names one (it is out of range, for the range check's message).
struct IndexSink {
    Sink<Tri> tris;
    bool discard = false;          // several chunks, the file has no elements of this kind
    std::size_t absent_prefix = 0; // single chunk: leading triangles with no index, not yet stored
    std::size_t discarded = 0;
    std::optional<FirstIndex> first;

    static constexpr Tri kNone{kAbsent, kAbsent, kAbsent};
    void push(const Tri& t, const long long* written) {
        const bool none = t == kNone;
        if (discard) {
            if (!none && !first)
                for (int k = 0; k < 3; ++k)
                    if (t[k] != kAbsent) { first = FirstIndex{discarded, k, written[k]}; break; }
            ++discarded;
            return;
        }
        if (!tris.slice && tris.own.empty()) {
            if (none) { ++absent_prefix; return; }
            tris.own.assign(absent_prefix, kNone);
        }
        tris.push(t);
    }
    std::size_t size() const { return discard ? discarded : tris.size() + (tris.own.empty() ? absent_prefix : 0); }
};

// How many elements of each kind a chunk holds (the counting pass).
struct Counts {
    std::size_t v = 0, vt = 0, vn = 0, tri = 0;
};

// What one chunk of the text parses to. Line numbers are chunk-local (1 = its first line).
struct Chunk {
    const char* begin = nullptr;
    const char* end = nullptr;
    uint32_t lines = 0;
    Counts counted;  // by the counting pass (several chunks only)
    Counts parsed;   // written by the parse
    Sink<Vec3> v, vn;
    Sink<Vec2> vt;
    Sink<Tri> tv;            // per triangle: vertex indices
    IndexSink tvt, tvn;      // texture and normal indices
    Sink<uint32_t> tri_lines;
    // Corner indices too large for the encoding above: relative (value = position relative
    // to the chunk's first element) or absolute (value = 0-based index).
    struct Deferred {
        uint32_t tri;
        uint8_t corner, slot;  // slot 0 vertex, 1 texture, 2 normal
        bool relative;
        int64_t value;
    };
    std::vector<Deferred> deferred;
    // Relative indices in reading order that reach further back than every earlier one of
    // their slot (the running minima): only these can be the first to point before the
    // file's first element, which the merge decides once the counts before the chunk are known.
    struct BackReference {
        uint32_t line;
        uint8_t slot;
        int64_t value;       // position relative to the chunk's first element (< 0)
        long long original;  // as written, for the message
    };
    std::vector<BackReference> back_references;
    bool any_relative = false;
    std::size_t faces = 0, polygons = 0, faces_without_uvs = 0, ignored_elements = 0;
    uint32_t first_face_without_uv_line = 0;
    std::vector<std::pair<uint32_t, std::string>> warnings;
    std::optional<std::pair<uint32_t, std::string>> error;  // the first error: line, message
    struct Names {
        std::vector<std::string> local;  // in order of first use by a face
        std::vector<NameRun> runs;
        bool set = false;                 // an o / g / usemtl statement was seen in the chunk
        std::optional<std::string> last;  // its name after the last one (nullopt = the default)
    } names[3];
};

struct ChunkFailed {};

class ChunkParser {
public:
    explicit ChunkParser(Chunk& c) : m_c(c) {}

    void run() {
        try {
            parse();
        } catch (const ChunkFailed&) {
        }
        m_c.parsed = {m_c.v.size(), m_c.vt.size(), m_c.vn.size(), m_c.tv.size()};
        for (int k = 0; k < 3; ++k) {
            m_c.names[k].set = m_names[k].set;
            m_c.names[k].last = m_names[k].value;
        }
    }

private:
    struct NameState {
        bool set = false;
        std::optional<std::string> value;  // nullopt = the default name
        uint32_t cached = kAbsent;          // local index for the current value; kAbsent = stale
        std::unordered_map<std::string, uint32_t> index;
    };

    [[noreturn]] void fail(std::string what) {
        m_c.error.emplace(m_line, std::move(what));
        throw ChunkFailed{};
    }
    void warn(std::string what) {
        if (m_c.warnings.size() < kMaxWarnings) m_c.warnings.emplace_back(m_line, std::move(what));
    }
    float read_float(Cursor& c, const char* what) {
        c.skip_space();
        float v = 0.0f;
        const char* s = c.p;
        // from_chars rejects a leading '+', which some exporters write.
        if (s < c.end && *s == '+') ++s;
        auto [ptr, ec] = std::from_chars(s, c.end, v);
        if (ec == std::errc::result_out_of_range) fail(fmt::format("{} is out of float range", what));
        if (ec != std::errc() || (ptr < c.end && !is_space(*ptr) && *ptr != '\n')) {
            const std::string_view bad = c.word();
            fail(fmt::format("expected a number for {}, found '{}'", what, bad.empty() ? "end of line" : bad));
        }
        c.p = ptr;
        if (!std::isfinite(v)) fail(fmt::format("{} is not finite ({})", what, v));
        return v;
    }
    // One corner "v", "v/vt", "v//vn" or "v/vt/vn" as written (0 = absent).
    void read_corner(std::string_view tok, long long (&idx)[3]) {
        idx[0] = idx[1] = idx[2] = 0;
        const char* p = tok.data();
        const char* end = p + tok.size();
        for (int i = 0; i < 3 && p <= end; ++i) {
            if (p < end && *p != '/') {
                auto [ptr, ec] = parse_index(p, end, idx[i]);
                if (ec != std::errc() || (ptr < end && *ptr != '/'))
                    fail(fmt::format("malformed face corner '{}'", tok));
                p = ptr;
            } else if (i == 0) {
                fail(fmt::format("face corner '{}' has no vertex index", tok));
            }
            if (p < end && *p == '/') ++p;
            else break;
        }
        if (p < end) fail(fmt::format("malformed face corner '{}'", tok));
    }
    void face(Cursor& c);
    void name_statement(int kind, Cursor& c) {
        NameState& s = m_names[kind];
        const std::string_view n = c.rest();
        s.set = true;
        if (n.empty()) s.value.reset();
        else s.value = std::string(n);
        s.cached = kAbsent;
    }
    // The chunk-local name index of the current o / g / usemtl, interned on first use.
    uint32_t current_name(int kind) {
        NameState& s = m_names[kind];
        if (s.cached != kAbsent) return s.cached;
        if (!s.set) return s.cached = kInherited;
        // The default name is kept as the empty string in the chunk's tables and named in
        // the merge (chunks do not know the file's defaults).
        const std::string key = s.value ? "=" + *s.value : std::string();
        auto [it, inserted] = s.index.emplace(key, static_cast<uint32_t>(m_c.names[kind].local.size()));
        if (inserted) m_c.names[kind].local.push_back(key);
        return s.cached = it->second;
    }
    void parse();

    Chunk& m_c;
    uint32_t m_line = 0;
    NameState m_names[3];
    int64_t m_min_back[3] = {0, 0, 0};
    std::vector<long long> m_cv[3];  // the face's corners as written: vertex, texture, normal
};

void ChunkParser::face(Cursor& c) {
    for (auto& v : m_cv) v.clear();
    while (!c.at_eol()) {
        const std::string_view tok = c.word();
        if (tok[0] == '#') break;
        long long idx[3];
        read_corner(tok, idx);
        if (idx[0] == 0) fail("vertex index 0 is invalid (OBJ indices start at 1)");
        // A texture or normal index written as 0 (or left out: "v//vn", "v") is absent.
        for (int s = 0; s < 3; ++s) {
            m_cv[s].push_back(idx[s]);
            if (idx[s] >= 0) continue;
            const std::size_t count = s == 0 ? m_c.v.size() : s == 1 ? m_c.vt.size() : m_c.vn.size();
            const int64_t r = static_cast<int64_t>(count) + idx[s];
            if (r < 0 && r < m_min_back[s]) {
                m_min_back[s] = r;
                m_c.back_references.push_back({m_line, static_cast<uint8_t>(s), r, idx[s]});
            }
        }
    }
    const std::size_t n = m_cv[0].size();
    if (n < 3) fail(fmt::format("face has {} corner(s); at least 3 are needed", n));
    std::size_t with_uv = 0;
    for (long long i : m_cv[1]) with_uv += i != 0;
    if (with_uv != 0 && with_uv != n) fail("face gives texture indices for some corners but not all");
    if (with_uv == 0) {
        ++m_c.faces_without_uvs;
        if (!m_c.first_face_without_uv_line) m_c.first_face_without_uv_line = m_line;
    }
    ++m_c.faces;
    if (n > 3) ++m_c.polygons;

    uint32_t name_idx[3];
    for (int k = 0; k < 3; ++k) name_idx[k] = current_name(k);
    // Fan triangulation from the first corner; each triangle keeps its corners' own UV and
    // normal indices (so seams inside a polygon survive).
    for (std::size_t k = 1; k + 1 < n; ++k) {
        const uint32_t t = static_cast<uint32_t>(m_c.tv.size());
        for (int kind = 0; kind < 3; ++kind) {
            auto& runs = m_c.names[kind].runs;
            if (runs.empty() || runs.back().name != name_idx[kind]) runs.push_back({t, name_idx[kind]});
        }
        Tri tri[3];
        const std::size_t corners[3] = {0, k, k + 1};
        for (int j = 0; j < 3; ++j) {
            for (int s = 0; s < 3; ++s) {
                const long long written = m_cv[s][corners[j]];
                uint32_t stored;
                if (written == 0) {
                    stored = kAbsent;
                } else if (written > 0 && written - 1 <= static_cast<long long>(kMaxAbsolute)) {
                    stored = static_cast<uint32_t>(written - 1);
                } else {
                    const std::size_t count = s == 0 ? m_c.v.size() : s == 1 ? m_c.vt.size() : m_c.vn.size();
                    const int64_t r = static_cast<int64_t>(count) + written;
                    if (written < 0 && r >= -kBias && r <= kBias) {
                        stored = kRelative | static_cast<uint32_t>(r + kBias);
                        m_c.any_relative = true;
                    } else {
                        m_c.deferred.push_back({t, static_cast<uint8_t>(j), static_cast<uint8_t>(s), written < 0,
                                                written < 0 ? r : written - 1});
                        stored = kDeferred;
                    }
                }
                tri[s][j] = stored;
            }
        }
        m_c.tv.push(tri[0]);
        long long written[2][3];
        for (int j = 0; j < 3; ++j) {
            written[0][j] = m_cv[1][corners[j]];
            written[1][j] = m_cv[2][corners[j]];
        }
        m_c.tvt.push(tri[1], written[0]);
        m_c.tvn.push(tri[2], written[1]);
        m_c.tri_lines.push(m_line);
    }
}

// Estimates the chunk's element counts from the kinds of line (vertex, texture, normal,
// face) in 64 evenly spaced 1 KiB samples of its text (all of it when small); sections
// (all vertices, then all faces) are estimated to about 1/64 of the chunk, and 1/8 is
// added. `tri` counts face lines (a quad is two triangles): an estimate, not a bound.
Counts sample_counts(const Chunk& c) {
    constexpr std::size_t kSamples = 64, kSampleBytes = 1024;
    const std::size_t size = static_cast<std::size_t>(c.end - c.begin);
    const bool whole = size <= kSamples * kSampleBytes;
    std::size_t counts[4] = {0, 0, 0, 0};  // v, vt, vn, f
    std::size_t scanned = 0;
    for (std::size_t k = 0; k < (whole ? 1 : kSamples); ++k) {
        const char* p = whole ? c.begin : c.begin + size / kSamples * k;
        const char* stop = whole ? c.end : std::min(c.end, p + kSampleBytes);
        if (!whole) {  // start at a line
            const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(stop - p)));
            if (!nl) continue;
            p = nl + 1;
        }
        scanned += static_cast<std::size_t>(stop - p);
        while (p < stop) {
            while (p < stop && is_space(*p)) ++p;
            if (p + 1 < c.end) {
                if (p[0] == 'v') {
                    if (is_space(p[1])) ++counts[0];
                    else if (p[1] == 't') ++counts[1];
                    else if (p[1] == 'n') ++counts[2];
                } else if (p[0] == 'f' && (is_space(p[1]) || p[1] == 'o')) {
                    ++counts[3];
                }
            }
            const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(stop - p)));
            p = nl ? nl + 1 : stop;
        }
    }
    if (scanned == 0) return {};
    const double scale = whole ? 1.0 : 1.125 * double(size) / double(scanned);
    auto estimate = [&](int k) { return static_cast<std::size_t>(double(counts[k]) * scale) + (whole ? 0 : 64); };
    return Counts{estimate(0), estimate(1), estimate(2), estimate(3)};
}

// Bytes of the mesh arrays for these counts: positions and normals 12 bytes each, texture
// coordinates 8, per triangle 12 bytes of corner indices per kind present and 4 of line
// number (a face line of one-digit corners turns 2 bytes of text into 12-40 bytes).
uint64_t array_bytes(const Counts& n) {
    const uint64_t per_tri = 3 * 4 * (1 + (n.vt ? 1 : 0) + (n.vn ? 1 : 0)) + 4;
    return add_sat(add_sat(mul_sat(n.v + n.vn, 12), mul_sat(n.vt, 8)), mul_sat(n.tri, per_tri));
}

// Reserves the chunk's arrays by sample_counts, so they are written about once instead of
// regrown and copied. Only a hint: the arrays still grow when it falls short.
void reserve_by_sampling(Chunk& c) {
    const Counts n = sample_counts(c);
    c.v.reserve(n.v);
    c.vt.reserve(n.vt);
    c.vn.reserve(n.vn);
    c.tv.reserve(n.tri);
    if (n.vt) c.tvt.tris.reserve(n.tri);
    if (n.vn) c.tvn.tris.reserve(n.tri);
    c.tri_lines.reserve(n.tri);
}

// Words in [b, e): positions where a non-space follows a space (or the start). Branch-free,
// so the compiler vectorizes it; the counting pass spends most of its time here.
inline std::size_t count_words(const char* b, const char* e) {
    if (b >= e) return 0;
    const auto* u = reinterpret_cast<const unsigned char*>(b);
    const std::size_t n = static_cast<std::size_t>(e - b);
    auto space = [](unsigned char c) { return c == ' ' || (c >= '\t' && c <= '\r' && c != '\n'); };
    std::size_t words = space(u[0]) ? 0 : 1;
    for (std::size_t i = 1; i < n; ++i) words += static_cast<std::size_t>(space(u[i - 1]) & !space(u[i]));
    return words;
}

// The counting pass: what the parse will write, by the same tokenization (key word; a
// face's corners are the words up to the end of the line or a word starting with '#'),
// without reading numbers. Lines the parse rejects may be counted differently, but the
// parse stops at them, and every line before gives exactly the counted elements.
Counts count_chunk(const char* begin, const char* end) {
    Counts n;
    const char* p = begin;
    while (p < end) {
        const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
        const char* le = nl ? nl : end;
        while (p < le && is_space(*p)) ++p;
        // The key: the word at p, compared as the parse compares it.
        const char* k = p;
        while (k < le && !is_space(*k)) ++k;
        const std::string_view key(p, static_cast<std::size_t>(k - p));
        if (key == "v") {
            ++n.v;
        } else if (key == "vt") {
            ++n.vt;
        } else if (key == "vn") {
            ++n.vn;
        } else if (key == "f" || key == "fo") {
            std::size_t corners;
            if (!std::memchr(k, '#', static_cast<std::size_t>(le - k))) {
                corners = count_words(k, le);
            } else {  // a comment may end the corners: word by word, exactly as the parse
                Cursor c{k, le};
                corners = 0;
                while (!c.at_eol()) {
                    const std::string_view tok = c.word();
                    if (tok[0] == '#') break;
                    ++corners;
                }
            }
            if (corners >= 3) n.tri += corners - 2;
        }
        p = nl ? nl + 1 : end;
    }
    return n;
}

void ChunkParser::parse() {
    if (!m_c.v.slice) reserve_by_sampling(m_c);
    Cursor c{m_c.begin, m_c.end};
    while (c.p < c.end) {
        ++m_line;
        const std::string_view key = c.word();
        if (key.empty() || key[0] == '#') {
            c.next_line();
            continue;
        }
        if (key == "v") {
            Vec3 v;
            v.x = read_float(c, "vertex x");
            v.y = read_float(c, "vertex y");
            v.z = read_float(c, "vertex z");
            m_c.v.push(v);  // an optional w or vertex colour may follow; ignored
        } else if (key == "vt") {
            Vec2 t;
            t.x = read_float(c, "texture u");
            t.y = c.at_eol() ? 0.0f : read_float(c, "texture v");
            m_c.vt.push(t);
        } else if (key == "vn") {
            Vec3 n;
            n.x = read_float(c, "normal x");
            n.y = read_float(c, "normal y");
            n.z = read_float(c, "normal z");
            const float len = glm::length(n);
            if (!(len > 0.0f)) {
                warn("zero-length normal; faces using it get a computed normal");
                n = Vec3(0.0f);
            } else {
                n /= len;
            }
            m_c.vn.push(n);
        } else if (key == "f" || key == "fo") {
            face(c);
        } else if (key == "o") {
            name_statement(kObject, c);
        } else if (key == "g") {
            name_statement(kGroup, c);
        } else if (key == "usemtl") {
            name_statement(kMaterial, c);
        } else if (is_ignored_statement(key)) {
            if (key == "l" || key == "p") ++m_c.ignored_elements;
        } else {
            const bool printable = std::all_of(key.begin(), key.end(), [](unsigned char ch) {
                return ch >= 0x20 && ch < 0x7f;
            });
            if (!printable) fail("binary data where OBJ text was expected (is this an OBJ file?)");
            fail(fmt::format("unknown statement '{}'", key.substr(0, 32)));
        }
        c.next_line();
    }
    m_c.lines = m_line;
}

// Cuts [text, text + size) into about `target` pieces that end just after a '\n'.
std::vector<Chunk> cut_chunks(const char* text, std::size_t size, std::size_t target_bytes) {
    std::vector<Chunk> chunks;
    const char* const end = text + size;
    const char* p = text;
    while (p < end) {
        const char* stop = end;
        if (static_cast<std::size_t>(end - p) > target_bytes) {
            const char* nl = static_cast<const char*>(std::memchr(p + target_bytes - 1, '\n', end - (p + target_bytes - 1)));
            stop = nl ? nl + 1 : end;
        }
        Chunk c;
        c.begin = p;
        c.end = stop;
        chunks.push_back(std::move(c));
        p = stop;
    }
    return chunks;
}

// The mesh's arrays while they are being assembled (Tri entries still in the parse encoding
// until the merge resolves them).
struct Arrays {
    std::vector<Vec3> v, vn;
    std::vector<Vec2> vt;
    std::vector<Tri> tv, tvt, tvn;  // tvt, tvn empty: no corner has such an index (but see *_first)
    std::vector<uint32_t> tri_lines;
    std::optional<FirstIndex> tvt_first, tvn_first;  // the first corner with one, where tvt / tvn are empty
};

// Merges the parsed chunks in file order and finishes the mesh.
class Merger {
public:
    Merger(std::vector<Chunk>& chunks, Arrays& arrays, const std::string& name, MeshLoadReport& report, int nthreads)
        : m_chunks(chunks), m_a(arrays), m_name(name), m_report(report), m_nthreads(nthreads) {}

    Mesh merge(const MeshLoadOptions& options);

private:
    [[noreturn]] void fail_at(uint32_t line, const std::string& what) const {
        throw Error(fmt::format("{}:{}: {}", m_name, line, what));
    }
    void first_error();
    void resolve_indices();
    void name_triangles(Mesh& mesh) const;
    void check_ranges() const;

    std::vector<Chunk>& m_chunks;
    Arrays& m_a;
    const std::string& m_name;
    MeshLoadReport& m_report;
    int m_nthreads;
    std::vector<uint32_t> m_line_base;                     // lines before each chunk
    std::vector<std::array<std::size_t, 3>> m_count_base;  // v, vt, vn before each chunk
    std::vector<std::size_t> m_tri_base;                   // triangles before each chunk
    // Indices too large for a Tri entry: (global triangle, corner, slot) -> 0-based value.
    struct Huge { std::size_t tri; int corner, slot; int64_t value; };
    std::vector<Huge> m_huge;
};

// The error a single pass would have stopped at: in the first chunk that has one, the
// earlier of its own first error and its first relative index that points before the
// file's first element (known only now). Back references were recorded as they were read,
// so all of them come before the chunk's own error.
void Merger::first_error() {
    static constexpr const char* kWhat[3] = {"vertex", "texture", "normal"};
    for (std::size_t k = 0; k < m_chunks.size(); ++k) {
        const Chunk& c = m_chunks[k];
        for (const Chunk::BackReference& b : c.back_references)
            if (static_cast<int64_t>(m_count_base[k][b.slot]) + b.value < 0)
                fail_at(m_line_base[k] + b.line,
                        fmt::format("{} index {} refers before the first {}", kWhat[b.slot], b.original, kWhat[b.slot]));
        if (c.error) fail_at(m_line_base[k] + c.error->first, c.error->second);
    }
}

// Every index against the final counts (OBJ permits forward references): the first bad
// corner in file order, found in parallel, reported as a single pass would.
void Merger::check_ranges() const {
    const std::size_t counts[3] = {m_a.v.size(), m_a.vt.size(), m_a.vn.size()};
    const std::vector<Tri>* arrays[3] = {&m_a.tv, &m_a.tvt, &m_a.tvn};
    const std::optional<FirstIndex>* firsts[3] = {nullptr, &m_a.tvt_first, &m_a.tvn_first};
    auto bad = [&](std::size_t t, int k, int s) {
        if (arrays[s]->empty()) {  // no array kept: only its first index can be the first bad one
            const std::optional<FirstIndex>& f = *firsts[s];
            return f && f->tri == t && f->corner == k;
        }
        const uint32_t i = (*arrays[s])[t][k];
        if (i == kAbsent) return false;
        return i == kDeferred || i >= counts[s];
    };
    const std::size_t ntri = m_a.tv.size();
    const int64_t parts = std::max<int64_t>(1, std::min<int64_t>(int64_t(thread_count(m_nthreads)) * 8, int64_t(ntri >> 14)));
    std::vector<std::size_t> first_bad_in(static_cast<std::size_t>(parts), ntri);
    parallel_for(0, parts, 1, [&](int64_t pb, int64_t pe) {
        for (int64_t part = pb; part < pe; ++part) {
            const std::size_t b = ntri * part / parts, e = ntri * (part + 1) / parts;
            for (std::size_t t = b; t < e && first_bad_in[part] == ntri; ++t)
                for (int k = 0; k < 3; ++k)
                    for (int s = 0; s < 3; ++s)
                        if (bad(t, k, s)) first_bad_in[part] = t;
        }
    }, m_nthreads);
    const std::size_t t = *std::min_element(first_bad_in.begin(), first_bad_in.end());
    if (t == ntri) return;
    static constexpr const char* kWhat[3] = {"vertex", "texture", "normal"};
    static constexpr const char* kHave[3] = {"vertices", "texture coordinates", "normals"};
    for (int k = 0; k < 3; ++k)
        for (int s = 0; s < 3; ++s) {
            if (!bad(t, k, s)) continue;
            int64_t value = arrays[s]->empty() ? (*firsts[s])->written - 1 : (*arrays[s])[t][k];
            if (value == kDeferred && !arrays[s]->empty())
                for (const Huge& h : m_huge)
                    if (h.tri == t && h.corner == k && h.slot == s) value = h.value;
            fail_at(m_a.tri_lines[t], fmt::format("{} index {} out of range (file has {} {})", kWhat[s], value + 1,
                                                  counts[s], kHave[s]));
        }
}

// Chunk-local line numbers and relative indices become file-wide; deferred indices are
// written back (or kept aside when too large to be valid). In parallel over the chunks.
void Merger::resolve_indices() {
    std::vector<std::vector<Huge>> huge(m_chunks.size());
    parallel_for(0, static_cast<int64_t>(m_chunks.size()), 1, [&](int64_t kb, int64_t ke) {
        for (int64_t k = kb; k < ke; ++k) {
            const Chunk& c = m_chunks[k];
            const std::size_t t0 = m_tri_base[k], t1 = m_tri_base[k + 1];
            if (m_line_base[k] != 0)
                for (std::size_t t = t0; t < t1; ++t) m_a.tri_lines[t] += m_line_base[k];
            if (c.any_relative)
                for (int slot = 0; slot < 3; ++slot) {
                    std::vector<Tri>& arr = slot == 0 ? m_a.tv : slot == 1 ? m_a.tvt : m_a.tvn;
                    if (arr.empty()) continue;
                    const int64_t base = static_cast<int64_t>(m_count_base[k][slot]) - kBias;
                    for (std::size_t t = t0; t < t1; ++t)
                        for (uint32_t& i : arr[t])
                            if (i != kAbsent && i != kDeferred && (i & kRelative))
                                i = static_cast<uint32_t>(base + static_cast<int64_t>(i & ~kRelative));
                }
            for (const Chunk::Deferred& d : c.deferred) {
                const std::size_t t = t0 + d.tri;
                const int64_t value = d.relative ? static_cast<int64_t>(m_count_base[k][d.slot]) + d.value : d.value;
                std::vector<Tri>& arr = d.slot == 0 ? m_a.tv : d.slot == 1 ? m_a.tvt : m_a.tvn;
                if (arr.empty()) continue;  // no such array: its first index is kept aside
                Tri& tri = arr[t];
                if (value >= 0 && value <= static_cast<int64_t>(kMaxDirect)) tri[d.corner] = static_cast<uint32_t>(value);
                else huge[k].push_back({t, d.corner, d.slot, value});
            }
        }
    }, m_nthreads);
    for (const auto& h : huge) m_huge.insert(m_huge.end(), h.begin(), h.end());
}

// Names: a chunk's faces before its first statement inherit the name in force at the end
// of the chunks before it; the tables list names in order of first use.
void Merger::name_triangles(Mesh& mesh) const {
    const std::size_t nc = m_chunks.size(), ntri = m_tri_base[nc];
    const std::string defaults[3] = {mesh_stem(m_name), "default", ""};
    TriangleNames* tables[3] = {&mesh.objects, &mesh.groups, &mesh.materials};
    for (int kind = 0; kind < 3; ++kind) {
        TriangleNames& table = *tables[kind];
        std::unordered_map<std::string, uint32_t> index;
        auto intern = [&](const std::string& n) {
            auto [it, inserted] = index.emplace(n, static_cast<uint32_t>(table.names.size()));
            if (inserted) table.names.push_back(n);
            return it->second;
        };
        std::optional<std::string> state;  // in force before the chunk (nullopt = default)
        std::vector<std::pair<std::size_t, uint32_t>> runs;  // global first triangle, global name
        for (std::size_t k = 0; k < nc; ++k) {
            const Chunk::Names& cn = m_chunks[k].names[kind];
            std::vector<uint32_t> to_global(cn.local.size());
            uint32_t inherited = kAbsent;
            // Inherited faces come first in the chunk, so their name is used first.
            if (!cn.runs.empty() && cn.runs.front().name == kInherited) inherited = intern(state ? *state : defaults[kind]);
            for (std::size_t i = 0; i < cn.local.size(); ++i)
                to_global[i] = intern(cn.local[i].empty() ? defaults[kind] : cn.local[i].substr(1));
            for (const NameRun& r : cn.runs) {
                const uint32_t g = r.name == kInherited ? inherited : to_global[r.name];
                if (runs.empty() || runs.back().second != g) runs.emplace_back(m_tri_base[k] + r.first_tri, g);
            }
            if (cn.set) state = cn.last;
        }
        if (table.names.size() > 1) {
            table.of_triangle.resize(ntri);
            for (std::size_t r = 0; r < runs.size(); ++r) {
                const std::size_t e = r + 1 < runs.size() ? runs[r + 1].first : ntri;
                std::fill(table.of_triangle.begin() + runs[r].first, table.of_triangle.begin() + e, runs[r].second);
            }
        }
    }
}

Mesh Merger::merge(const MeshLoadOptions& options) {
    const std::size_t nc = m_chunks.size();
    m_line_base.assign(nc + 1, 0);
    m_count_base.assign(nc + 1, {0, 0, 0});
    m_tri_base.assign(nc + 1, 0);
    for (std::size_t k = 0; k < nc; ++k) {
        const Chunk& c = m_chunks[k];
        m_line_base[k + 1] = m_line_base[k] + c.lines;
        m_count_base[k + 1] = {m_count_base[k][0] + c.parsed.v, m_count_base[k][1] + c.parsed.vt,
                               m_count_base[k][2] + c.parsed.vn};
        m_tri_base[k + 1] = m_tri_base[k] + c.parsed.tri;
    }
    first_error();
    if (m_count_base[nc][0] != m_a.v.size() || m_count_base[nc][1] != m_a.vt.size() ||
        m_count_base[nc][2] != m_a.vn.size() || m_tri_base[nc] != m_a.tv.size())
        throw Error(m_name + ": OBJ reader: the chunks hold fewer elements than counted", ErrorKind::Internal);
    if (m_a.v.size() > kMaxDirect || m_a.vt.size() > kMaxDirect || m_a.vn.size() > kMaxDirect)
        throw Error(m_name + ": more vertices, texture coordinates or normals than relief can index (2^32 - 3)");

    // Counters and warnings, in file order.
    uint32_t first_face_without_uv_line = 0;
    std::size_t ignored_elements = 0;
    for (std::size_t k = 0; k < nc; ++k) {
        const Chunk& c = m_chunks[k];
        m_report.faces_in_file += c.faces;
        m_report.polygons_triangulated += c.polygons;
        m_report.faces_without_uvs += c.faces_without_uvs;
        ignored_elements += c.ignored_elements;
        if (!first_face_without_uv_line && c.first_face_without_uv_line)
            first_face_without_uv_line = m_line_base[k] + c.first_face_without_uv_line;
        for (const auto& [line, what] : c.warnings)
            if (m_report.warnings.size() < kMaxWarnings)
                m_report.warnings.push_back(fmt::format("{}:{}: {}", m_name, m_line_base[k] + line, what));
    }
    if (ignored_elements)
        m_report.warnings.push_back(fmt::format("{}: {} line/point elements ignored", m_name, ignored_elements));
    const std::size_t ntri = m_tri_base[nc];
    if (ntri == 0) throw Error(m_name + ": no faces (an OBJ mesh needs 'f' lines)");

    resolve_indices();
    Mesh mesh;
    mesh.name = m_name;
    name_triangles(mesh);
    check_ranges();

    if (options.require_uvs && m_report.faces_without_uvs > 0)
        fail_at(first_face_without_uv_line,
                fmt::format("face has no texture coordinates ({} of {} faces lack them; UVs are required)",
                            m_report.faces_without_uvs, m_report.faces_in_file));

    mesh.positions = std::move(m_a.v);
    mesh.triangles = std::move(m_a.tv);
    const bool any_uv = m_report.faces_without_uvs < m_report.faces_in_file;
    if (any_uv) {
        mesh.uvs = std::move(m_a.vt);
        if (m_report.faces_without_uvs) {
            m_report.warnings.push_back(fmt::format(
                "{}:{}: {} faces have no texture coordinates (first here); they get UV (0,0)",
                m_name, first_face_without_uv_line, m_report.faces_without_uvs));
            mesh.uvs.push_back(Vec2(0.0f));
        }
        const uint32_t no_uv = static_cast<uint32_t>(mesh.uvs.size()) - 1;
        std::vector<Tri>& tvt = m_a.tvt;
        if (tvt.empty()) tvt.assign(ntri, IndexSink::kNone);  // a chunk with no UVs at all kept none
        if (m_report.faces_without_uvs)
            parallel_for(0, static_cast<int64_t>(ntri), 1 << 16, [&](int64_t b, int64_t e) {
                for (int64_t t = b; t < e; ++t)
                    for (uint32_t& i : tvt[t])
                        if (i == kAbsent) i = no_uv;
            }, m_nthreads);
        mesh.uv_tris = std::move(tvt);
    }
    std::vector<Tri>().swap(m_a.tvt);
    // Corners without a usable normal get UINT32_MAX (kAbsent), filled in by finish_loaded_mesh.
    std::vector<Tri>& tvn = m_a.tvn;
    bool any_normal = false;
    for (const Tri& t : tvn)
        if (t[0] != kAbsent || t[1] != kAbsent || t[2] != kAbsent) { any_normal = true; break; }
    if (any_normal) {
        const std::vector<Vec3>& vn = m_a.vn;
        std::vector<uint8_t> zero_normal(vn.size());
        bool any_zero = false;
        for (std::size_t i = 0; i < vn.size(); ++i) any_zero |= (zero_normal[i] = vn[i] == Vec3(0.0f));
        if (any_zero)
            parallel_for(0, static_cast<int64_t>(ntri), 1 << 16, [&](int64_t b, int64_t e) {
                for (int64_t t = b; t < e; ++t)
                    for (uint32_t& i : tvn[t])
                        if (i != kAbsent && zero_normal[i]) i = kAbsent;
            }, m_nthreads);
        mesh.normals = std::move(m_a.vn);
        mesh.normal_tris = std::move(tvn);
    }
    std::vector<Tri>().swap(m_a.tvn);
    m_report.format = "obj";
    finish_loaded_mesh(mesh, options, m_report, &m_a.tri_lines);
    return mesh;
}

}  // namespace

Mesh parse_obj(std::string_view text, const std::string& name, const MeshLoadOptions& options,
               MeshLoadReport* report) {
    MeshLoadReport local;
    MeshLoadReport& rep = report ? *report : local;
    const int threads = thread_count(options.nthreads);
    std::size_t chunk_bytes = options.obj_chunk_bytes;
    if (chunk_bytes == 0) {
        // A few chunks per thread balance the load when other processes share the cores;
        // small files are parsed in one piece.
        chunk_bytes = threads == 1 ? text.size()
                                   : std::max<std::size_t>(std::size_t(4) << 20, text.size() / (4 * threads) + 1);
    }
    std::vector<Chunk> chunks = cut_chunks(text.data(), text.size(), std::max<std::size_t>(1, chunk_bytes));
    Arrays a;
    if (chunks.size() == 1) {
        // One piece (one thread, or a small file): the arrays grow as it is parsed, so the
        // budget is checked against the sampled estimate first (the parallel path below
        // counts exactly).
        const Counts guess = sample_counts(chunks[0]);
        check_memory_budget(array_bytes(guess), fmt::format("{}: reading about {} vertices and {} faces (estimated "
                                                            "from samples of the file)",
                                                            name, guess.v, guess.tri));
        ChunkParser(chunks[0]).run();
        Chunk& c = chunks[0];
        a.v = std::move(c.v.own);
        a.vt = std::move(c.vt.own);
        a.vn = std::move(c.vn.own);
        a.tv = std::move(c.tv.own);
        // A chunk whose triangles all lack the index kept no array: tvt / tvn stay empty.
        a.tvt = std::move(c.tvt.tris.own);
        a.tvn = std::move(c.tvn.tris.own);
        a.tri_lines = std::move(c.tri_lines.own);
    } else if (!chunks.empty()) {
        const int64_t nc = static_cast<int64_t>(chunks.size());
        parallel_for(0, nc, 1, [&](int64_t b, int64_t e) {
            for (int64_t k = b; k < e; ++k) chunks[k].counted = count_chunk(chunks[k].begin, chunks[k].end);
        }, options.nthreads);
        Counts total;
        for (const Chunk& c : chunks) {
            total.v += c.counted.v;
            total.vt += c.counted.vt;
            total.vn += c.counted.vn;
            total.tri += c.counted.tri;
        }
        // The arrays' bytes, known exactly now, against the memory budget before allocating.
        check_memory_budget(array_bytes(total),
                            fmt::format("{}: reading {} vertices and {} triangles", name, total.v, total.tri));
        a.v.resize(total.v);
        a.vt.resize(total.vt);
        a.vn.resize(total.vn);
        a.tv.resize(total.tri);
        if (total.vt) a.tvt.resize(total.tri);
        if (total.vn) a.tvn.resize(total.tri);
        a.tri_lines.resize(total.tri);
        Counts at;
        for (Chunk& c : chunks) {
            c.v.attach(a.v, at.v, c.counted.v);
            c.vt.attach(a.vt, at.vt, c.counted.vt);
            c.vn.attach(a.vn, at.vn, c.counted.vn);
            c.tv.attach(a.tv, at.tri, c.counted.tri);
            if (total.vt) c.tvt.tris.attach(a.tvt, at.tri, c.counted.tri);
            else c.tvt.discard = true;
            if (total.vn) c.tvn.tris.attach(a.tvn, at.tri, c.counted.tri);
            else c.tvn.discard = true;
            c.tri_lines.attach(a.tri_lines, at.tri, c.counted.tri);
            at.v += c.counted.v;
            at.vt += c.counted.vt;
            at.vn += c.counted.vn;
            at.tri += c.counted.tri;
        }
        parallel_for(0, nc, 1, [&](int64_t b, int64_t e) {
            for (int64_t k = b; k < e; ++k) ChunkParser(chunks[k]).run();
        }, options.nthreads);
        std::size_t tri_base = 0;
        for (const Chunk& c : chunks) {
            if (c.tvt.first && !a.tvt_first) a.tvt_first = FirstIndex{tri_base + c.tvt.first->tri, c.tvt.first->corner, c.tvt.first->written};
            if (c.tvn.first && !a.tvn_first) a.tvn_first = FirstIndex{tri_base + c.tvn.first->tri, c.tvn.first->corner, c.tvn.first->written};
            tri_base += c.parsed.tri;
        }
    }
    Merger merger(chunks, a, name, rep, options.nthreads);
    return merger.merge(options);
}

}  // namespace relief
