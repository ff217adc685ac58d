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

}  // namespace

void write_png(const std::string& path, int width, int height, int channels, int bits, std::span<const uint8_t> samples,
               const std::map<std::string, std::string>& attributes, bool linear, const PngEncoding& enc) {
    AtomicOutput out(path);
    write_png(out, width, height, channels, bits, samples, attributes, linear, enc);
    out.commit();
}

void write_png(AtomicOutput& out, int width, int height, int channels, int bits, std::span<const uint8_t> samples,
               const std::map<std::string, std::string>& attributes, bool linear, const PngEncoding& enc) {
    const std::string& path = out.target_path();
    if (width <= 0 || height <= 0 || channels < 1 || channels > 4 || (bits != 8 && bits != 16))
        throw Error(fmt::format("write_png: {}x{} with {} channels of {} bits cannot be a PNG", width, height,
                                channels, bits),
                    ErrorKind::Internal);
    const std::size_t bytes_per_sample = bits / 8;
    const std::size_t row_bytes = std::size_t(width) * channels * bytes_per_sample;
    if (samples.size() != row_bytes * height)
        throw Error(fmt::format("write_png: {} bytes of samples for {} rows of {}", samples.size(), height, row_bytes),
                    ErrorKind::Internal);
    const std::size_t bpp = std::size_t(channels) * bytes_per_sample;
    const int level = enc.compression < 0 ? 6 : std::min(enc.compression, 9);
    std::vector<int> types;  // PNG filter types allowed
    const int mask = enc.filter <= 0 ? 0xf8 : enc.filter;
    for (int t = 0; t < 5; ++t)
        if (mask & (8 << t)) types.push_back(t);
    if (types.empty()) types.push_back(0);

    // ---- filtered scanlines: a filter-type byte and the row, big-endian samples ----------
    const std::size_t line = row_bytes + 1;
    std::vector<uint8_t> filtered(line * height);
    parallel_for(0, height, 16, [&](int64_t y0, int64_t y1) {
        std::vector<uint8_t> cur(row_bytes), prev(row_bytes), trial(types.size() > 1 ? row_bytes : 0);
        auto load = [&](int64_t y, std::vector<uint8_t>& row) {
            if (y < 0) {
                std::fill(row.begin(), row.end(), uint8_t(0));
                return;
            }
            const uint8_t* src = samples.data() + std::size_t(y) * row_bytes;
            if (bytes_per_sample == 1) {
                std::memcpy(row.data(), src, row_bytes);
            } else {
                for (std::size_t i = 0; i < row_bytes; i += 2) {  // native uint16 -> big-endian
                    uint16_t v;
                    std::memcpy(&v, src + i, 2);
                    row[i] = uint8_t(v >> 8);
                    row[i + 1] = uint8_t(v);
                }
            }
        };
        load(y0 - 1, prev);
        for (int64_t y = y0; y < y1; ++y) {
            load(y, cur);
            uint8_t* out = filtered.data() + std::size_t(y) * line;
            if (types.size() == 1) {
                out[0] = uint8_t(types[0]);
                filter_row(types[0], cur.data(), prev.data(), row_bytes, bpp, out + 1);
            } else {
                uint64_t best = UINT64_MAX;
                for (int t : types) {
                    filter_row(t, cur.data(), prev.data(), row_bytes, bpp, trial.data());
                    const uint64_t c = filter_cost(trial.data(), row_bytes);
                    if (c < best) {
                        best = c;
                        out[0] = uint8_t(t);
                        std::memcpy(out + 1, trial.data(), row_bytes);
                    }
                }
            }
            std::swap(cur, prev);
        }
    }, enc.nthreads);

    // ---- strips deflated in parallel, each primed with the 32 KB before it ----------------
    const int nstrips = (height + kPngStripRows - 1) / kPngStripRows;
    std::vector<std::vector<uint8_t>> packed(nstrips);
    std::vector<uLong> adlers(nstrips);
    std::vector<std::string> failures(nstrips);
    parallel_for(0, nstrips, 1, [&](int64_t s0, int64_t s1) {
        for (int64_t s = s0; s < s1; ++s) {
            const std::size_t begin = std::size_t(s) * kPngStripRows * line;
            const std::size_t end = std::min(filtered.size(), begin + std::size_t(kPngStripRows) * line);
            const std::size_t n = end - begin;
            adlers[s] = adler32_z(adler32(0L, Z_NULL, 0), filtered.data() + begin, n);
            z_stream zs{};
            if (deflateInit2(&zs, level, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
                failures[s] = "deflateInit2 failed";
                continue;
            }
            if (s > 0) {
                const std::size_t d = std::min<std::size_t>(32768, begin);
                deflateSetDictionary(&zs, filtered.data() + begin - d, static_cast<uInt>(d));
            }
            std::vector<uint8_t>& out = packed[s];
            out.resize(deflateBound(&zs, n) + 64);
            zs.next_in = filtered.data() + begin;
            zs.avail_in = static_cast<uInt>(n);
            zs.next_out = out.data();
            zs.avail_out = static_cast<uInt>(out.size());
            const int flush = s + 1 == nstrips ? Z_FINISH : Z_SYNC_FLUSH;
            const int rc = deflate(&zs, flush);
            const bool ok = (flush == Z_FINISH ? rc == Z_STREAM_END : rc == Z_OK) && zs.avail_in == 0 &&
                            zs.avail_out > 0;
            out.resize(out.size() - zs.avail_out);
            deflateEnd(&zs);
            if (!ok) failures[s] = fmt::format("deflate failed ({})", rc);
        }
    }, enc.nthreads);
    for (const std::string& f : failures)
        if (!f.empty()) throw Error(path + ": " + f, ErrorKind::Internal);
    filtered.clear();
    filtered.shrink_to_fit();
    uLong adler = adler32(0L, Z_NULL, 0);
    for (int s = 0; s < nstrips; ++s) {
        const std::size_t len = std::min<std::size_t>(std::size_t(kPngStripRows), std::size_t(height - s * kPngStripRows)) * line;
        adler = adler32_combine(adler, adlers[s], static_cast<z_off_t>(len));
    }

    // ---- the file ---------------------------------------------------------------------------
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
    // The zlib stream: header (deflate, 32 KB window, the level's FLEVEL, check bits), the
    // strips, the Adler-32 of all filtered bytes; cut into IDAT chunks of at most 1 MB.
    const int flevel = level < 2 ? 0 : level < 6 ? 1 : level == 6 ? 2 : 3;
    const uint8_t cmf = 0x78;
    uint8_t flg = uint8_t(flevel << 6);
    flg = uint8_t(flg + (31 - (cmf * 256 + flg) % 31) % 31);
    std::vector<uint8_t> idat{cmf, flg};
    constexpr std::size_t kIdat = std::size_t(1) << 20;
    auto emit = [&](bool last) {
        std::size_t pos = 0;
        while (idat.size() - pos >= kIdat || (last && pos < idat.size())) {
            const std::size_t n = std::min(kIdat, idat.size() - pos);
            w.chunk("IDAT", idat.data() + pos, n);
            pos += n;
        }
        idat.erase(idat.begin(), idat.begin() + static_cast<std::ptrdiff_t>(pos));
    };
    for (int s = 0; s < nstrips; ++s) {
        idat.insert(idat.end(), packed[s].begin(), packed[s].end());
        std::vector<uint8_t>().swap(packed[s]);
        emit(false);
    }
    put32(idat, uint32_t(adler));
    emit(true);
    w.chunk("IEND", nullptr, 0);
}

}  // namespace relief
