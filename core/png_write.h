#pragma once
// A PNG encoder that compresses on several threads. OpenImageIO writes PNG through libpng,
// whose zlib stream is made by one thread: a 2048^2 16-bit RGB map (24 MB of samples)
// takes 0.4-0.6 s at zlib level 1, most of a large bake's write phase. The image is cut
// into strips of kPngStripRows rows (a fixed count, so the file does not depend on the
// thread count); each strip's rows are filtered and deflated on its own thread, primed
// with the last 32 KB of the strip before (deflateSetDictionary, as pigz does), so matches
// still reach across strip borders and the file is within a fraction of a per cent of a
// one-thread stream's size; the strips' raw deflate streams end on byte boundaries
// (Z_SYNC_FLUSH) and are concatenated into one zlib stream, whose Adler-32 is combined from
// the strips' (adler32_combine); each strip is one IDAT chunk, its CRC computed by the
// strip's thread. Rows are made on demand by the strip that needs them (PngRowSource), so
// neither the samples, the filtered bytes nor deflate's worst-case output exist at image
// size: fresh memory is what large writes spend most on (docs/bake.md, "Writing PNG").
// The file is a standard PNG (signature, IHDR, gAMA, tEXt chunks, IDAT, IEND) that libpng,
// OpenImageIO and every viewer read; docs/bake.md has the measured sizes and times.
//
// Metadata is written the way OpenImageIO's PNG writer does, so relief reads it back
// unchanged: one tEXt chunk per attribute (keyword = the attribute's name; ImageDescription
// as "Description"), a gAMA chunk of 1.0 for linear data.
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>

namespace relief {

class AtomicOutput;

/// Rows per independently compressed strip.
constexpr int kPngStripRows = 64;

/// libpng's filter bits, as in ImageWriteOptions::png_filter: 8 none, 16 sub, 32 up,
/// 64 average, 128 Paeth; several bits (or -1, all five) choose per row the filter whose
/// output has the smallest sum of absolute values (libpng's heuristic).
struct PngEncoding {
    int compression = 1;  ///< zlib level 0..9 (-1: 6)
    int filter = 32;
    int nthreads = 0;     ///< 0: all cores
};

/// zlib levels up to this one (the fast ones) code a strip by run lengths alone when a
/// sample of it shows that deflate's match search gains nothing there (noisy maps).
constexpr int kPngAdaptiveMaxLevel = 3;

/// Writes `samples` (row-major, top row first, `channels` interleaved, 1..4 channels;
/// 8-bit if `bits` is 8, else 16-bit in native byte order) into `out`'s temporary as a PNG:
/// grey, grey + alpha, RGB or RGBA, alpha unassociated. `attributes` become tEXt chunks (in
/// map order); `linear` adds gAMA 1.0. The caller commits `out`. Throws relief::Error (kind
/// Output) naming the target when a write fails, (Internal) for inconsistent arguments.
void write_png(AtomicOutput& out, int width, int height, int channels, int bits, std::span<const uint8_t> samples,
               const std::map<std::string, std::string>& attributes, bool linear, const PngEncoding& encoding);

/// Produces row y (0 = top) of the image in PNG's sample layout (channels interleaved,
/// 16-bit samples big-endian), width * channels * bits / 8 bytes, into `row`. Called from
/// several threads at once, in any order, some rows more than once: a pure function of y.
using PngRowSource = std::function<void(int y, uint8_t* row)>;

/// The same with rows made on demand (by the strip that needs them), so no image-sized
/// copy of the samples exists: the image writer quantizes floats straight into PNG rows.
void write_png(AtomicOutput& out, int width, int height, int channels, int bits, const PngRowSource& rows,
               const std::map<std::string, std::string>& attributes, bool linear, const PngEncoding& encoding);

/// The same to `path`, atomically (a temporary beside it, renamed over it when complete).
void write_png(const std::string& path, int width, int height, int channels, int bits,
               std::span<const uint8_t> samples, const std::map<std::string, std::string>& attributes, bool linear,
               const PngEncoding& encoding);

}  // namespace relief
