// PLY reader (ASCII and binary, either endianness) straight into flat arrays: no halfedge
// connectivity is built, so a 400k-triangle high poly loads as fast as the file can be
// read, and every error names the element and line (ASCII) or byte offset (binary).
#include <fmt/format.h>

#include "core/error.h"
#include "core/parallel.h"
#include "mesh/load.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

namespace relief {
namespace {

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64, Invalid };

PlyType parse_type(const std::string& t) {
    if (t == "char" || t == "int8") return PlyType::Int8;
    if (t == "uchar" || t == "uint8") return PlyType::UInt8;
    if (t == "short" || t == "int16") return PlyType::Int16;
    if (t == "ushort" || t == "uint16") return PlyType::UInt16;
    if (t == "int" || t == "int32") return PlyType::Int32;
    if (t == "uint" || t == "uint32") return PlyType::UInt32;
    if (t == "float" || t == "float32") return PlyType::Float32;
    if (t == "double" || t == "float64") return PlyType::Float64;
    return PlyType::Invalid;
}

int type_size(PlyType t) {
    switch (t) {
        case PlyType::Int8: case PlyType::UInt8: return 1;
        case PlyType::Int16: case PlyType::UInt16: return 2;
        case PlyType::Int32: case PlyType::UInt32: case PlyType::Float32: return 4;
        case PlyType::Float64: return 8;
        default: return 0;
    }
}

struct Property {
    std::string name;
    PlyType type = PlyType::Invalid;
    bool is_list = false;
    PlyType count_type = PlyType::Invalid;
};

struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> props;
};

enum class Format { Ascii, BinaryLE, BinaryBE };

std::string printable(std::string_view s, std::size_t max = 24) {
    std::string out;
    for (unsigned char c : s.substr(0, max)) out += (c >= 0x20 && c < 0x7f) ? char(c) : '?';
    if (s.size() > max) out += "...";
    return out;
}

// Reads values in file order from the body, ASCII or binary, with bounds checks.
class BodyReader {
public:
    BodyReader(const std::string& path, std::string_view data, std::size_t pos, Format f, uint32_t line)
        : m_path(path), m_data(data), m_pos(pos), m_format(f), m_line(line) {}

    double read(PlyType t, const char* what) {
        if (m_format == Format::Ascii) return read_ascii(what);
        const int n = type_size(t);
        if (m_pos + n > m_data.size())
            throw Error(fmt::format("{}: file ends inside {} (truncated at byte {})", m_path, what, m_data.size()));
        unsigned char b[8];
        std::memcpy(b, m_data.data() + m_pos, n);
        m_pos += n;
        if ((m_format == Format::BinaryBE) != (std::endian::native == std::endian::big))
            for (int i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
        switch (t) {
            case PlyType::Int8: { int8_t v; std::memcpy(&v, b, 1); return v; }
            case PlyType::UInt8: return b[0];
            case PlyType::Int16: { int16_t v; std::memcpy(&v, b, 2); return v; }
            case PlyType::UInt16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
            case PlyType::Int32: { int32_t v; std::memcpy(&v, b, 4); return v; }
            case PlyType::UInt32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
            case PlyType::Float32: { float v; std::memcpy(&v, b, 4); return v; }
            case PlyType::Float64: { double v; std::memcpy(&v, b, 8); return v; }
            default: return 0.0;
        }
    }
    /// A list length: a whole number in [0, 10^6] (no real face or list is longer).
    long long read_count(PlyType t, const char* what) {
        const double c = read(t, what);
        if (!(c >= 0.0 && c <= 1e6) || c != std::floor(c))
            throw Error(fmt::format("{}: bad list length {} in {}", where(), c, what));
        return static_cast<long long>(c);
    }
    std::size_t pos() const { return m_pos; }
    void seek(std::size_t pos) { m_pos = pos; }
    std::string where() const {
        return m_format == Format::Ascii ? fmt::format("{}:{}", m_path, m_line)
                                         : fmt::format("{} (byte {})", m_path, m_pos);
    }

private:
    double read_ascii(const char* what) {
        while (m_pos < m_data.size() && std::isspace(static_cast<unsigned char>(m_data[m_pos]))) {
            if (m_data[m_pos] == '\n') ++m_line;
            ++m_pos;
        }
        if (m_pos >= m_data.size())
            throw Error(fmt::format("{}:{}: file ends inside {} (truncated)", m_path, m_line, what));
        const char* s = m_data.data() + m_pos;
        const char* end = m_data.data() + m_data.size();
        const char* e = s;
        while (e < end && !std::isspace(static_cast<unsigned char>(*e))) ++e;
        double v = 0.0;
        const char* start = (*s == '+') ? s + 1 : s;
        auto [ptr, ec] = std::from_chars(start, e, v);
        if (ec != std::errc() || ptr != e)
            throw Error(fmt::format("{}:{}: expected a number for {}, found '{}'", m_path, m_line, what,
                                    printable(std::string_view(s, e - s))));
        m_pos = static_cast<std::size_t>(e - m_data.data());
        return v;
    }

    const std::string& m_path;
    std::string_view m_data;
    std::size_t m_pos;
    Format m_format;
    uint32_t m_line;
};

// ---- binary fast paths --------------------------------------------------------------
// Binary files with fixed-size records are converted in parallel straight from the file's
// bytes (the common layouts: float vertex properties, faces as "list uchar int"). They give
// exactly what the value-by-value reader gives, errors included; anything else (ASCII,
// list or double vertex properties, faces that are not all triangles, other face
// properties) takes the value-by-value path.

template <class T>
T load_as(const unsigned char* p, bool swap) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, p, sizeof(T));
    if (swap)
        for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
}

double load_value(const unsigned char* p, PlyType t, bool swap) {
    switch (t) {
        case PlyType::Int8: return load_as<int8_t>(p, false);
        case PlyType::UInt8: return p[0];
        case PlyType::Int16: return load_as<int16_t>(p, swap);
        case PlyType::UInt16: return load_as<uint16_t>(p, swap);
        case PlyType::Int32: return load_as<int32_t>(p, swap);
        case PlyType::UInt32: return load_as<uint32_t>(p, swap);
        case PlyType::Float32: return load_as<float>(p, swap);
        case PlyType::Float64: return load_as<double>(p, swap);
        default: return 0.0;
    }
}

// One vertex field: its byte offset in the record and its type; -1 = not in the file.
struct Field {
    int offset = -1;
    PlyType type = PlyType::Invalid;
    float get(const unsigned char* rec, bool swap) const {
        if (type == PlyType::Float32) return load_as<float>(rec + offset, swap);
        return static_cast<float>(load_value(rec + offset, type, swap));
    }
};

// Vertex records of fixed size with no double property (so no value can be out of float
// range): positions (and normals, UVs) in parallel. Returns false when the layout does not
// qualify. A non-finite position is reported for the first such vertex, as the value-by-value
// reader does.
bool fast_vertices(const std::string& path, std::string_view data, std::size_t pos, Format format, const Element& e,
                   const int idx[8], Mesh& mesh, bool vertex_uv, bool vertex_normal, int nthreads) {
    if (format == Format::Ascii) return false;
    std::size_t stride = 0;
    std::vector<int> offsets(e.props.size());
    for (std::size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        if (p.is_list || p.type == PlyType::Float64) return false;
        offsets[k] = static_cast<int>(stride);
        stride += static_cast<std::size_t>(type_size(p.type));
    }
    if (stride == 0 || e.count > (data.size() - pos) / stride) return false;  // the generic reader reports it
    Field f[8];
    for (int i = 0; i < 8; ++i)
        if (idx[i] >= 0) f[i] = Field{offsets[idx[i]], e.props[idx[i]].type};
    const bool swap = (format == Format::BinaryBE) != (std::endian::native == std::endian::big);
    const auto* base = reinterpret_cast<const unsigned char*>(data.data()) + pos;
    const std::size_t n = static_cast<std::size_t>(e.count);
    std::vector<std::size_t> first_bad(static_cast<std::size_t>(std::max(1, thread_count(nthreads))) * 8, n);
    const int64_t parts = static_cast<int64_t>(first_bad.size());
    parallel_for(0, parts, 1, [&](int64_t pb, int64_t pe) {
        for (int64_t part = pb; part < pe; ++part) {
            const std::size_t b = n * part / parts, end = n * (part + 1) / parts;
            for (std::size_t i = b; i < end; ++i) {
                const unsigned char* rec = base + i * stride;
                const Vec3 p(f[0].get(rec, swap), f[1].get(rec, swap), f[2].get(rec, swap));
                if (!is_finite(p) && first_bad[part] == n) first_bad[part] = i;
                mesh.positions[i] = p;
                if (vertex_normal) mesh.normals[i] = Vec3(f[3].get(rec, swap), f[4].get(rec, swap), f[5].get(rec, swap));
                if (vertex_uv) mesh.uvs[i] = Vec2(f[6].get(rec, swap), f[7].get(rec, swap));
            }
        }
    }, nthreads);
    const std::size_t bad = *std::min_element(first_bad.begin(), first_bad.end());
    if (bad < n) throw Error(fmt::format("{}: vertex {} has a non-finite coordinate", path, bad + 1));
    return true;
}

// A face element whose only property is the vertex list, every face a triangle: fixed
// records (count, 3 indices) read in parallel. Returns false, having written nothing that
// matters, when some face is not a triangle or the layout does not qualify; an index out
// of range is reported for the first such face with the byte position the value-by-value
// reader would name.
bool fast_triangles(const std::string& path, std::string_view data, std::size_t pos, Format format, const Element& e,
                    std::size_t nvertices, Mesh& mesh, MeshLoadReport& report, int nthreads) {
    if (format == Format::Ascii || e.props.size() != 1 || !e.props[0].is_list) return false;
    const Property& p = e.props[0];
    if (p.type == PlyType::Float32 || p.type == PlyType::Float64) return false;
    const std::size_t cs = static_cast<std::size_t>(type_size(p.count_type)), is = static_cast<std::size_t>(type_size(p.type));
    const std::size_t stride = cs + 3 * is;
    if (e.count > (data.size() - pos) / stride) return false;
    const bool swap = (format == Format::BinaryBE) != (std::endian::native == std::endian::big);
    const auto* base = reinterpret_cast<const unsigned char*>(data.data()) + pos;
    const std::size_t n = static_cast<std::size_t>(e.count);
    mesh.triangles.resize(n);
    std::atomic<bool> not_triangles{false};
    // First face with an index out of range, and which corner.
    std::vector<std::pair<std::size_t, int>> first_bad(static_cast<std::size_t>(std::max(1, thread_count(nthreads))) * 8,
                                                       {n, 0});
    const int64_t parts = static_cast<int64_t>(first_bad.size());
    parallel_for(0, parts, 1, [&](int64_t pb, int64_t pe) {
        for (int64_t part = pb; part < pe && !not_triangles.load(std::memory_order_relaxed); ++part) {
            const std::size_t b = n * part / parts, end = n * (part + 1) / parts;
            for (std::size_t i = b; i < end; ++i) {
                const unsigned char* rec = base + i * stride;
                if (load_value(rec, p.count_type, swap) != 3.0) {
                    not_triangles = true;
                    break;
                }
                Tri& t = mesh.triangles[i];
                for (int k = 0; k < 3; ++k) {
                    const double v = load_value(rec + cs + k * is, p.type, swap);
                    if (!(v >= 0) || v >= static_cast<double>(nvertices)) {
                        if (first_bad[part].first == n) first_bad[part] = {i, k};
                        t[k] = 0;
                    } else {
                        t[k] = static_cast<uint32_t>(v);
                    }
                }
            }
        }
    }, nthreads);
    if (not_triangles) {
        mesh.triangles.clear();
        return false;
    }
    const auto bad = *std::min_element(first_bad.begin(), first_bad.end());
    if (bad.first < n) {
        const unsigned char* rec = base + bad.first * stride;
        const double v = load_value(rec + cs + bad.second * is, p.type, swap);
        const std::size_t after = pos + bad.first * stride + cs + (bad.second + 1) * is;
        throw Error(fmt::format("{} (byte {}): face {}: vertex index {} out of range (file has {} vertices)", path,
                                after, bad.first + 1, v, nvertices));
    }
    report.faces_in_file += n;
    return true;
}

}  // namespace

Mesh load_ply(const std::string& path, std::string_view data, const MeshLoadOptions& options,
              MeshLoadReport& report) {
    // ---- header ----
    if (data.rfind("ply", 0) != 0 || data.size() < 4 || (data[3] != '\n' && data[3] != '\r'))
        throw Error(path + ":1: not a PLY file (it must start with 'ply')");
    Format format = Format::Ascii;
    bool have_format = false;
    std::vector<Element> elements;
    std::size_t pos = 0;
    uint32_t line = 0;
    bool ended = false;
    while (pos < data.size() && pos < (1u << 20)) {
        std::size_t eol = data.find('\n', pos);
        if (eol == std::string::npos) eol = data.size();
        std::string l(data.substr(pos, eol - pos));
        if (!l.empty() && l.back() == '\r') l.pop_back();
        pos = eol + 1;
        ++line;
        std::vector<std::string> w;
        for (std::size_t i = 0; i < l.size();) {
            while (i < l.size() && std::isspace(static_cast<unsigned char>(l[i]))) ++i;
            std::size_t j = i;
            while (j < l.size() && !std::isspace(static_cast<unsigned char>(l[j]))) ++j;
            if (j > i) w.push_back(l.substr(i, j - i));
            i = j;
        }
        if (w.empty() || w[0] == "comment" || w[0] == "obj_info" || w[0] == "ply") continue;
        if (w[0] == "end_header") { ended = true; break; }
        if (w[0] == "format") {
            if (w.size() < 2) throw Error(fmt::format("{}:{}: 'format' needs a value", path, line));
            if (w[1] == "ascii") format = Format::Ascii;
            else if (w[1] == "binary_little_endian") format = Format::BinaryLE;
            else if (w[1] == "binary_big_endian") format = Format::BinaryBE;
            else throw Error(fmt::format("{}:{}: unknown PLY format '{}'", path, line, printable(w[1])));
            have_format = true;
        } else if (w[0] == "element") {
            if (w.size() < 3) throw Error(fmt::format("{}:{}: 'element' needs a name and a count", path, line));
            Element e;
            e.name = w[1];
            auto [p, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
            if (ec != std::errc() || p != w[2].data() + w[2].size())
                throw Error(fmt::format("{}:{}: bad element count '{}'", path, line, printable(w[2])));
            elements.push_back(e);
        } else if (w[0] == "property") {
            if (elements.empty()) throw Error(fmt::format("{}:{}: property before any element", path, line));
            Property p;
            if (w.size() >= 5 && w[1] == "list") {
                p.is_list = true;
                p.count_type = parse_type(w[2]);
                p.type = parse_type(w[3]);
                p.name = w[4];
                if (p.count_type == PlyType::Invalid || p.count_type == PlyType::Float32 ||
                    p.count_type == PlyType::Float64 || p.type == PlyType::Invalid)
                    throw Error(fmt::format("{}:{}: bad list property types", path, line));
            } else if (w.size() >= 3) {
                p.type = parse_type(w[1]);
                p.name = w[2];
                if (p.type == PlyType::Invalid)
                    throw Error(fmt::format("{}:{}: unknown property type '{}'", path, line, printable(w[1])));
            } else {
                throw Error(fmt::format("{}:{}: malformed property line", path, line));
            }
            elements.back().props.push_back(p);
        } else {
            throw Error(fmt::format("{}:{}: unknown header keyword '{}'", path, line, printable(w[0])));
        }
    }
    if (!ended) throw Error(path + ": PLY header has no 'end_header' line");
    if (!have_format) throw Error(path + ": PLY header has no 'format' line");

    // Reject counts the file cannot hold before allocating anything.
    uint64_t need = 0;
    for (const Element& e : elements) {
        uint64_t per = 0;
        for (const Property& p : e.props)
            per += format == Format::Ascii ? 2 : (p.is_list ? type_size(p.count_type) : type_size(p.type));
        if (per && e.count > (data.size() - pos) / per + 1)
            throw Error(fmt::format("{}: element '{}' claims {} entries, which need at least {} bytes, but the "
                                    "file has only {} after the header (truncated or corrupt)",
                                    path, printable(e.name), e.count, e.count * per, data.size() - pos));
        need += e.count * per;
    }
    if (need > data.size() - pos)
        throw Error(fmt::format("{}: PLY header declares data needing at least {} bytes, but the file has only {} "
                                "after the header (truncated or corrupt)", path, need, data.size() - pos));

    // ---- body ----
    Mesh mesh;
    mesh.name = path;
    BodyReader in(path, data, pos, format, line);
    bool vertex_uv = false, vertex_normal = false, face_uv = false;
    std::size_t nvertices = 0;
    for (const Element& e : elements) {
        if (e.name == "vertex") {
            int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, iu = -1, iv = -1;
            for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
                const std::string& n = e.props[k].name;
                if (e.props[k].is_list) continue;
                if (n == "x") ix = k; else if (n == "y") iy = k; else if (n == "z") iz = k;
                else if (n == "nx") inx = k; else if (n == "ny") iny = k; else if (n == "nz") inz = k;
                else if (n == "u" || n == "s" || n == "texture_u" || n == "texture_s") iu = k;
                else if (n == "v" || n == "t" || n == "texture_v" || n == "texture_t") iv = k;
            }
            if (ix < 0 || iy < 0 || iz < 0) throw Error(path + ": vertex element lacks x, y or z");
            vertex_uv = iu >= 0 && iv >= 0;
            vertex_normal = inx >= 0 && iny >= 0 && inz >= 0;
            nvertices = e.count;
            mesh.positions.resize(e.count);
            if (vertex_uv) mesh.uvs.resize(e.count);
            if (vertex_normal) mesh.normals.resize(e.count);
            const int idx[8] = {ix, iy, iz, inx, iny, inz, iu, iv};
            if (fast_vertices(path, data, in.pos(), format, e, idx, mesh, vertex_uv, vertex_normal, options.nthreads)) {
                std::size_t stride = 0;
                for (const Property& p : e.props) stride += static_cast<std::size_t>(type_size(p.type));
                in.seek(in.pos() + stride * e.count);
                continue;
            }
            std::vector<double> vals(e.props.size(), 0.0);
            for (uint64_t i = 0; i < e.count; ++i) {
                for (std::size_t k = 0; k < e.props.size(); ++k) {
                    const Property& p = e.props[k];
                    if (p.is_list) {
                        const long long c = in.read_count(p.count_type, "a vertex list");
                        for (long long j = 0; j < c; ++j) in.read(p.type, "a vertex list");
                    } else {
                        vals[k] = in.read(p.type, "a vertex property");
                    }
                }
                // Values outside float range are errors (converting them would be undefined).
                for (double v : vals)
                    if (std::isfinite(v) && std::abs(v) > std::numeric_limits<float>::max())
                        throw Error(fmt::format("{}: vertex {}: value {} is out of float range", path, i + 1, v));
                const Vec3 p(vals[ix], vals[iy], vals[iz]);
                if (!is_finite(p)) throw Error(fmt::format("{}: vertex {} has a non-finite coordinate", path, i + 1));
                mesh.positions[i] = p;
                if (vertex_uv) mesh.uvs[i] = Vec2(vals[iu], vals[iv]);
                if (vertex_normal) mesh.normals[i] = Vec3(vals[inx], vals[iny], vals[inz]);
            }
        } else if (e.name == "face") {
            int iidx = -1, itex = -1;
            for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
                if (!e.props[k].is_list) continue;
                if (e.props[k].name == "vertex_indices" || e.props[k].name == "vertex_index") iidx = k;
                if (e.props[k].name == "texcoord") itex = k;
            }
            if (iidx < 0) throw Error(path + ": face element has no vertex_indices list");
            face_uv = itex >= 0 && !vertex_uv;
            if (!face_uv && mesh.triangles.empty() &&
                fast_triangles(path, data, in.pos(), format, e, nvertices, mesh, report, options.nthreads)) {
                in.seek(in.pos() + (type_size(e.props[0].count_type) + 3 * type_size(e.props[0].type)) * e.count);
                continue;
            }
            std::vector<uint32_t> fv;
            std::vector<Vec2> ft;
            mesh.triangles.reserve(e.count);
            for (uint64_t f = 0; f < e.count; ++f) {
                fv.clear();
                ft.clear();
                for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
                    const Property& p = e.props[k];
                    if (!p.is_list) { in.read(p.type, "a face property"); continue; }
                    const long long n = in.read_count(p.count_type, "a face list");
                    for (long long j = 0; j < n; ++j) {
                        const double v = in.read(p.type, "a face index");
                        if (k == iidx) {
                            if (!(v >= 0) || v >= static_cast<double>(nvertices))
                                throw Error(fmt::format("{}: face {}: vertex index {} out of range (file has {} vertices)",
                                                        in.where(), f + 1, v, nvertices));
                            fv.push_back(static_cast<uint32_t>(v));
                        } else if (k == itex) {
                            if (!(std::abs(v) <= std::numeric_limits<float>::max()))
                                throw Error(fmt::format("{}: face {}: texcoord {} is not a finite float", in.where(), f + 1, v));
                            if (j % 2 == 0) ft.emplace_back(static_cast<float>(v), 0.0f);
                            else ft.back().y = static_cast<float>(v);
                        }
                    }
                }
                if (fv.size() < 3)
                    throw Error(fmt::format("{}: face {} has {} corner(s); at least 3 are needed", in.where(), f + 1, fv.size()));
                if (face_uv && ft.size() != fv.size())
                    throw Error(fmt::format("{}: face {} has {} texcoords for {} corners", in.where(), f + 1, ft.size(), fv.size()));
                ++report.faces_in_file;
                if (fv.size() > 3) ++report.polygons_triangulated;
                for (std::size_t k = 1; k + 1 < fv.size(); ++k) {
                    const std::size_t c3[3] = {0, k, k + 1};
                    mesh.triangles.push_back({fv[c3[0]], fv[c3[1]], fv[c3[2]]});
                    if (face_uv) {
                        Tri u;
                        for (int j = 0; j < 3; ++j) {
                            u[j] = static_cast<uint32_t>(mesh.uvs.size());
                            mesh.uvs.push_back(ft[c3[j]]);
                        }
                        mesh.uv_tris.push_back(u);
                    }
                }
            }
        } else {
            // Other elements (edges, materials...) are skipped value by value. One with no
            // properties holds no data whatever its count (found by fuzzing: a 10^15-entry
            // empty element must not loop).
            if (e.props.empty()) continue;
            for (uint64_t i = 0; i < e.count; ++i)
                for (const Property& p : e.props) {
                    if (p.is_list) {
                        const long long c = in.read_count(p.count_type, "a list");
                        for (long long j = 0; j < c; ++j) in.read(p.type, "a list");
                    } else {
                        in.read(p.type, "a property");
                    }
                }
        }
    }
    if (mesh.triangles.empty()) throw Error(path + ": no faces");
    std::atomic<bool> bad_uv{false}, bad_normal{false};
    parallel_for(0, static_cast<int64_t>(mesh.uvs.size()), 1 << 16, [&](int64_t b, int64_t e) {
        for (int64_t i = b; i < e; ++i)
            if (!is_finite(mesh.uvs[i])) bad_uv = true;
    }, options.nthreads);
    if (bad_uv) throw Error(path + ": a texture coordinate is not finite");
    if (vertex_uv) mesh.uv_tris = mesh.triangles;
    if (vertex_normal) {
        parallel_for(0, static_cast<int64_t>(mesh.normals.size()), 1 << 16, [&](int64_t b, int64_t e) {
            for (int64_t i = b; i < e; ++i) {
                Vec3& n = mesh.normals[i];
                const float len = glm::length(n);
                if (!(len > 0.0f) || !std::isfinite(len)) bad_normal = true;
                else n /= len;
            }
        }, options.nthreads);
        const bool ok = !bad_normal;
        if (ok) {
            mesh.normal_tris = mesh.triangles;
        } else {
            mesh.normals.clear();
            report.warnings.push_back(path + ": zero or non-finite vertex normals; computed smooth normals instead");
        }
    }
    report.format = "ply";
    finish_loaded_mesh(mesh, options, report);
    return mesh;
}

}  // namespace relief
