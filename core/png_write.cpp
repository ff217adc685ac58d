#include <fmt/format.h>

#include "core/png_write.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parallel.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace relief {

namespace {

void put32(std::vector<uint8_t>& v, uint32_t x) {
    v.push_back(uint8_t(x >> 24));
    v.push_back(uint8_t(x >> 16));
    v.push_back(uint8_t(x >> 8));
    v.push_back(uint8_t(x));
}

// Writes whole chunks to an AtomicOutput (whose write() checks every write(2) and names
// the target).
class ChunkWriter {
public:
    explicit ChunkWriter(AtomicOutput& out) : m_out(out) {}

    void raw(const void* data, std::size_t n) {
        if (n) m_out.write(data, n);
    }
    void chunk(const char type[4], const uint8_t* data, std::size_t n) {
        std::array<uint8_t, 8> head{uint8_t(n >> 24), uint8_t(n >> 16), uint8_t(n >> 8), uint8_t(n),
                                    uint8_t(type[0]), uint8_t(type[1]), uint8_t(type[2]), uint8_t(type[3])};
        uLong crc = crc32(0L, head.data() + 4, 4);
        if (n) crc = crc32_z(crc, data, n);
        raw(head.data(), head.size());
        raw(data, n);
        const std::array<uint8_t, 4> c{uint8_t(crc >> 24), uint8_t(crc >> 16), uint8_t(crc >> 8), uint8_t(crc)};
        raw(c.data(), c.size());
    }

private:
    AtomicOutput& m_out;
};

inline uint8_t paeth(int a, int b, int c) {
    const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
    return uint8_t(pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
}

// Filters one row (raw bytes `cur`, the row above `prev`, all zero for the first row) with
// PNG filter type `type` into out[0 .. n).
void filter_row(int type, const uint8_t* cur, const uint8_t* prev, std::size_t n, std::size_t bpp, uint8_t* out) {
    switch (type) {
        case 0: std::memcpy(out, cur, n); break;
        case 1:
            for (std::size_t i = 0; i < n; ++i) out[i] = uint8_t(cur[i] - (i >= bpp ? cur[i - bpp] : 0));
            break;
        case 2:
            for (std::size_t i = 0; i < n; ++i) out[i] = uint8_t(cur[i] - prev[i]);
            break;
        case 3:
            for (std::size_t i = 0; i < n; ++i)
                out[i] = uint8_t(cur[i] - ((int(i >= bpp ? cur[i - bpp] : 0) + int(prev[i])) >> 1));
            break;
        default:
            for (std::size_t i = 0; i < n; ++i)
                out[i] = uint8_t(cur[i] - paeth(i >= bpp ? cur[i - bpp] : 0, prev[i], i >= bpp ? prev[i - bpp] : 0));
            break;
    }
}

// libpng's heuristic for choosing among several filters: the smallest sum of the output
// bytes read as signed magnitudes.
uint64_t filter_cost(const uint8_t* out, std::size_t n) {
    uint64_t s = 0;
    for (std::size_t i = 0; i < n; ++i) s += out[i] < 128 ? out[i] : 256 - out[i];
    return s;
}

// Whether a strip is better coded by run lengths and Huffman codes alone (zlib's Z_RLE)
// than with deflate's match search. On noisy data (a sculpt's normal map: the low byte of
// every 16-bit sample is noise) the search finds almost nothing and costs twice the time;
// on smooth data it halves the size. The strip's last 16 KB are compressed both ways, the
// search primed with the 8 KB before them (the rows above are where filtered image data
// finds its matches; the real compression has them too); run lengths are chosen when they
// are no larger. Measured (2048^2 16-bit maps, 2 threads): the sculpt's map 46 % faster
// and 1.9 % smaller, a flat plane's 13 % faster and 1.6 % smaller, the smooth bumpy
// sphere's the same size and 2.5 % slower (the trials). The choice depends only on the
// bytes, not on the thread count.
// `filtered` holds the filtered bytes up to the strip's end, `available` of them.
bool run_length_pays(z_stream& zs, std::vector<uint8_t>& scratch, const uint8_t* filtered, std::size_t available,
                     std::size_t strip_bytes, int level) {
    constexpr std::size_t kSample = 16384, kDictionary = 8192;
    const std::size_t len = std::min(strip_bytes, kSample);
    const std::size_t at = available - len;
    auto compressed_size = [&](int strategy) -> std::size_t {
        if (deflateReset(&zs) != Z_OK || deflateParams(&zs, level, strategy) != Z_OK) return SIZE_MAX;
        // (Run lengths reach one byte back: only the search needs the bytes before.)
        const std::size_t dictionary = strategy == Z_RLE ? 0 : std::min<std::size_t>(at, kDictionary);
        if (dictionary > 0) deflateSetDictionary(&zs, filtered + at - dictionary, static_cast<uInt>(dictionary));
        scratch.resize(deflateBound(&zs, len) + 64);
        zs.next_in = const_cast<uint8_t*>(filtered + at);
        zs.avail_in = static_cast<uInt>(len);
        zs.next_out = scratch.data();
        zs.avail_out = static_cast<uInt>(scratch.size());
        return deflate(&zs, Z_FINISH) == Z_STREAM_END ? scratch.size() - zs.avail_out : SIZE_MAX;
    };
    const std::size_t searched = compressed_size(Z_DEFAULT_STRATEGY);
    const std::size_t runs = compressed_size(Z_RLE);
    return runs != SIZE_MAX && searched != SIZE_MAX && runs <= searched;
}

}  // namespace

void write_png(const std::string& path, int width, int height, int channels, int bits, std::span<const uint8_t> samples,
               const std::map<std::string, std::string>& attributes, bool linear, const PngEncoding& enc) {
    AtomicOutput out(path);
    write_png(out, width, height, channels, bits, samples, attributes, linear, enc);
    out.commit();
}

void write_png(AtomicOutput& out, int width, int height, int channels, int bits, std::span<const uint8_t> samples,
               const std::map<std::string, std::string>& attributes, bool linear, const PngEncoding& enc) {
    const std::size_t bytes_per_sample = bits == 16 ? 2 : 1;
    const std::size_t row_bytes = std::size_t(std::max(width, 0)) * std::size_t(std::max(channels, 0)) * bytes_per_sample;
    if (samples.size() != row_bytes * std::size_t(std::max(height, 0)))
        throw Error(fmt::format("write_png: {} bytes of samples for {} rows of {}", samples.size(), height, row_bytes),
                    ErrorKind::Internal);
    const PngRowSource rows = [&](int y, uint8_t* row) {
        const uint8_t* src = samples.data() + std::size_t(y) * row_bytes;
        if (bytes_per_sample == 1) {
            std::memcpy(row, src, row_bytes);
            return;
        }
        for (std::size_t i = 0; i < row_bytes; i += 2) {  // native uint16 -> big-endian
            uint16_t v;
            std::memcpy(&v, src + i, 2);
            row[i] = uint8_t(v >> 8);
            row[i + 1] = uint8_t(v);
        }
    };
    write_png(out, width, height, channels, bits, rows, attributes, linear, enc);
}

void write_png(AtomicOutput& out, int width, int height, int channels, int bits, const PngRowSource& rows,
               const std::map<std::string, std::string>& attributes, bool linear, const PngEncoding& enc) {
    const std::string& path = out.target_path();
    if (width <= 0 || height <= 0 || channels < 1 || channels > 4 || (bits != 8 && bits != 16))
        throw Error(fmt::format("write_png: {}x{} with {} channels of {} bits cannot be a PNG", width, height,
                                channels, bits),
                    ErrorKind::Internal);
    const std::size_t bytes_per_sample = bits / 8;
    const std::size_t row_bytes = std::size_t(width) * channels * bytes_per_sample;
    const std::size_t bpp = std::size_t(channels) * bytes_per_sample;
    const int level = enc.compression < 0 ? 6 : std::min(enc.compression, 9);
    std::vector<int> types;  // PNG filter types allowed
    const int mask = enc.filter <= 0 ? 0xf8 : enc.filter;
    for (int t = 0; t < 5; ++t)
        if (mask & (8 << t)) types.push_back(t);
    if (types.empty()) types.push_back(0);

    // ---- the chunks before the image data ----------------------------------------------------
    ChunkWriter w(out);
    static constexpr uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    w.raw(kSignature, 8);
    std::vector<uint8_t> b;
    put32(b, uint32_t(width));
    put32(b, uint32_t(height));
    static constexpr uint8_t kColourType[5] = {0, 0, 4, 2, 6};  // by channel count
    b.insert(b.end(), {uint8_t(bits), kColourType[channels], 0, 0, 0});
    w.chunk("IHDR", b.data(), b.size());
    if (linear) {
        b.clear();
        put32(b, 100000);  // gamma 1.0
        w.chunk("gAMA", b.data(), b.size());
    }
    for (const auto& [key, value] : attributes) {
        // tEXt: a keyword of 1 to 79 bytes, a zero byte, the text (no zero bytes).
        if (key.empty() || key.size() > 79 || key.find('\0') != std::string::npos) continue;
        b.assign(key.begin(), key.end());
        b.push_back(0);
        b.insert(b.end(), value.begin(), std::find(value.begin(), value.end(), '\0'));
        w.chunk("tEXt", b.data(), b.size());
    }

    // ---- the strips: filtered and deflated in parallel, then written in order --------------
    // Filtered scanlines are a filter-type byte and the row. Each strip is filtered and
    // deflated by one task, which also refilters the rows whose last 32 KB prime its
    // dictionary (so no image-sized buffer of filtered bytes exists, and the zlib stream is
    // the same as if one thread had filtered everything first).
    const std::size_t line = row_bytes + 1;
    const int dictionary_rows = int(std::min<std::size_t>((32768 + line - 1) / line, std::size_t(height)));
    const int nstrips = (height + kPngStripRows - 1) / kPngStripRows;
    const std::size_t head_bytes = 8;  // an IDAT chunk's length and type, filled in when written
    const int flevel = level < 2 ? 0 : level < 6 ? 1 : level == 6 ? 2 : 3;
    const uint8_t cmf = 0x78;
    uint8_t flg = uint8_t(flevel << 6);
    flg = uint8_t(flg + (31 - (cmf * 256 + flg) % 31) % 31);

    // Each strip becomes one IDAT chunk: [length][IDAT][zlib header, first strip only]
    // [deflate data][Adler-32 of all filtered bytes, last strip only][CRC], its CRC computed
    // by the strip's task. (Writing finished strips from the tasks, while later ones still
    // compress, measured 10 % slower on 2 cores than writing them all afterwards.)
    struct Strip {
        std::vector<uint8_t> chunk;
        uLong adler = 0, crc = 0;
        std::size_t filtered_bytes = 0;
    };
    std::vector<Strip> strips(nstrips);
    std::vector<std::string> failures(nstrips);
    parallel_for(0, nstrips, 1, [&](int64_t s0, int64_t s1) {
        std::vector<uint8_t> cur(row_bytes), prev(row_bytes), trial(types.size() > 1 ? row_bytes : 0);
        std::vector<uint8_t> filtered, deflated, trial_out;
        z_stream zs{};
        if (deflateInit2(&zs, level, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
            failures[s0] = "deflateInit2 failed";
            return;
        }
        for (int64_t s = s0; s < s1; ++s) {
            const int y_begin = int(s) * kPngStripRows;
            const int y_end = std::min(height, y_begin + kPngStripRows);
            const int y_first = std::max(0, y_begin - dictionary_rows);  // first row filtered here
            filtered.resize(std::size_t(y_end - y_first) * line);
            if (y_first > 0) rows(y_first - 1, prev.data());
            else std::fill(prev.begin(), prev.end(), uint8_t(0));
            for (int y = y_first; y < y_end; ++y) {
                rows(y, cur.data());
                uint8_t* o = filtered.data() + std::size_t(y - y_first) * line;
                if (types.size() == 1) {
                    o[0] = uint8_t(types[0]);
                    filter_row(types[0], cur.data(), prev.data(), row_bytes, bpp, o + 1);
                } else {
                    uint64_t best = UINT64_MAX;
                    for (int t : types) {
                        filter_row(t, cur.data(), prev.data(), row_bytes, bpp, trial.data());
                        const uint64_t c = filter_cost(trial.data(), row_bytes);
                        if (c < best) {
                            best = c;
                            o[0] = uint8_t(t);
                            std::memcpy(o + 1, trial.data(), row_bytes);
                        }
                    }
                }
                std::swap(cur, prev);
            }
            Strip& st = strips[s];
            const std::size_t begin = std::size_t(y_begin - y_first) * line;  // the strip in `filtered`
            const std::size_t n = filtered.size() - begin;
            st.filtered_bytes = n;
            st.adler = adler32_z(adler32(0L, Z_NULL, 0), filtered.data() + begin, n);
            const bool run_length = level >= 1 && level <= kPngAdaptiveMaxLevel &&
                                    run_length_pays(zs, trial_out, filtered.data(), filtered.size(), n, level);
            deflateReset(&zs);
            deflateParams(&zs, level, run_length ? Z_RLE : Z_DEFAULT_STRATEGY);
            if (begin > 0) {
                const std::size_t d = std::min<std::size_t>(32768, begin);
                deflateSetDictionary(&zs, filtered.data() + begin - d, static_cast<uInt>(d));
            }
            deflated.resize(deflateBound(&zs, n) + 64);
            zs.next_in = filtered.data() + begin;
            zs.avail_in = static_cast<uInt>(n);
            zs.next_out = deflated.data();
            zs.avail_out = static_cast<uInt>(deflated.size());
            const int flush = s + 1 == nstrips ? Z_FINISH : Z_SYNC_FLUSH;
            const int rc = deflate(&zs, flush);
            if (!((flush == Z_FINISH ? rc == Z_STREAM_END : rc == Z_OK) && zs.avail_in == 0 && zs.avail_out > 0)) {
                failures[s] = fmt::format("deflate failed ({})", rc);
                break;
            }
            const std::size_t m = deflated.size() - zs.avail_out;
            st.chunk.reserve(head_bytes + 2 + m + 8);
            st.chunk.assign(head_bytes, 0);
            st.chunk[4] = 'I', st.chunk[5] = 'D', st.chunk[6] = 'A', st.chunk[7] = 'T';
            if (s == 0) st.chunk.insert(st.chunk.end(), {cmf, flg});
            st.chunk.insert(st.chunk.end(), deflated.begin(), deflated.begin() + static_cast<std::ptrdiff_t>(m));
            st.crc = crc32_z(0L, st.chunk.data() + 4, st.chunk.size() - 4);
        }
        deflateEnd(&zs);
    }, enc.nthreads);
    for (const std::string& f : failures)
        if (!f.empty()) throw Error(path + ": " + f, ErrorKind::Internal);
    uLong adler = adler32(0L, Z_NULL, 0);
    for (int s = 0; s < nstrips; ++s) {
        Strip& st = strips[s];
        adler = adler32_combine(adler, st.adler, static_cast<z_off_t>(st.filtered_bytes));
        uLong crc = st.crc;
        if (s + 1 == nstrips) {
            const std::size_t at = st.chunk.size();
            put32(st.chunk, uint32_t(adler));
            crc = crc32_z(crc, st.chunk.data() + at, 4);
        }
        const std::size_t data_bytes = st.chunk.size() - head_bytes;
        for (int i = 0; i < 4; ++i) st.chunk[i] = uint8_t(data_bytes >> (24 - 8 * i));
        put32(st.chunk, uint32_t(crc));
        w.raw(st.chunk.data(), st.chunk.size());
        std::vector<uint8_t>().swap(st.chunk);
    }
    w.chunk("IEND", nullptr, 0);
}

}  // namespace relief
