#!/usr/bin/env python3
"""Writes tests/data/hostile: the bad-input corpus of tests/hostile_corpus_test.cpp.

Files an attacker (or an unlucky pipeline) hands relief: 0-byte, truncated and lying-header
PNG/TIFF/EXR/BMP/TGA/HDR images, 64- and 65-channel images, NaN/Inf texels, sRGB-tagged normal
maps, hostile OBJ/PLY/OFF/STL meshes, and malformed batch manifests. Python standard library
only (zlib, struct); deterministic (fixed seeds), so re-running it rewrites the same bytes.
tests/data/hostile/EXPECT says per file what relief must do:
  fail  every command that reads it as that kind of input refuses it (exit 3; compare: 4)
  ok    it is valid: the commands succeed
  any   valid or not depending on the reader: success, or an input error naming the file
Usage: scripts/make_hostile_corpus.py [OUTDIR]   (default tests/data/hostile)
"""
import os
import random
import struct
import sys
import zlib

OUT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "tests", "data", "hostile")
expect = []


def put(kind, name, data, verdict):
    d = os.path.join(OUT, kind)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)
    expect.append(f"{kind}/{name} {verdict}")


# ---- PNG ---------------------------------------------------------------------------------
def chunk(t, data):
    return struct.pack(">I", len(data)) + t + data + struct.pack(">I", zlib.crc32(t + data) & 0xFFFFFFFF)


def png(w, h, depth=8, ctype=2, rows=None, extra=b"", idat=None, iend=True, ihdr_crc_ok=True, interlace=0):
    ch = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}.get(ctype, 3)
    if idat is None:
        if rows is None:
            rng = random.Random(w * 131 + h)
            rowbytes = (w * ch * depth + 7) // 8
            rows = b"".join(b"\x00" + bytes(rng.randrange(256) for _ in range(rowbytes)) for _ in range(h))
        idat = zlib.compress(rows)
    ihdr = struct.pack(">IIBBBBB", w, h, depth, ctype, 0, 0, interlace)
    c = chunk(b"IHDR", ihdr)
    if not ihdr_crc_ok:
        c = c[:-4] + b"\xde\xad\xbe\xef"
    data = b"\x89PNG\r\n\x1a\n" + c + extra + chunk(b"IDAT", idat)
    if iend:
        data += chunk(b"IEND", b"")
    return data


def rows16(w, h, ch, value_fn):
    out = b""
    for y in range(h):
        out += b"\x00" + b"".join(struct.pack(">H", value_fn(x, y, c)) for x in range(w) for c in range(ch))
    return out


normal_rows = rows16(32, 32, 3, lambda x, y, c: [32768, 32768, 65535][c])
good = png(32, 32, 16, 2, rows=normal_rows)
put("images", "png_valid_normal16.png", good, "ok")
put("images", "png_empty.png", b"", "fail")
put("images", "png_signature_only.png", good[:8], "fail")
put("images", "png_cut_in_ihdr.png", good[:20], "fail")
put("images", "png_cut_in_idat.png", good[: len(good) // 2], "fail")
put("images", "png_cut_before_iend.png", good[:-12], "any")
put("images", "png_lying_16384_rgba16.png", png(16384, 16384, 16, 6, idat=zlib.compress(b"\x00" * 16)), "fail")
put("images", "png_lying_16384_gray1.png", png(16384, 16384, 1, 0, idat=zlib.compress(b"\x00" * 16)), "fail")
put("images", "png_lying_65535x4096_rgb8.png", png(65535, 4096, 8, 2, idat=zlib.compress(b"\x00" * 64)), "fail")
put("images", "png_over_side_limit.png", png(100000, 1, 8, 0, idat=zlib.compress(b"\x00" * 64)), "fail")
put("images", "png_zero_width.png", png(0, 16, 8, 2, idat=zlib.compress(b"")), "fail")
put("images", "png_bad_ihdr_crc.png", png(8, 8, 8, 2, ihdr_crc_ok=False), "fail")
put("images", "png_bad_colour_type.png", png(8, 8, 8, 5), "fail")
put("images", "png_bad_bit_depth.png", png(8, 8, 3, 2), "fail")
put("images", "png_palette_without_plte.png", png(8, 8, 8, 3), "fail")
put("images", "png_garbage_idat.png", png(8, 8, 8, 2, idat=bytes(random.Random(7).randrange(256) for _ in range(300))), "fail")
put("images", "png_short_idat.png", png(64, 64, 8, 2, rows=b"\x00" * 100), "fail")
put("images", "png_no_iend.png", png(8, 8, 8, 2, iend=False), "any")
put("images", "png_huge_text_length.png",
    good[:33] + struct.pack(">I", 0x7FFFFFF0) + b"tEXt" + b"x" * 32 + good[33:], "fail")
put("images", "png_trailing_garbage.png", good + b"\x00garbage" * 100, "any")
put("images", "png_interlaced_cut.png", png(64, 64, 8, 2, interlace=1)[:700], "fail")
put("images", "png_random_bytes.png", bytes(random.Random(11).randrange(256) for _ in range(4096)), "fail")
put("images", "png_text_file.png", b"this is not an image\n" * 20, "fail")
put("images", "png_srgb_tagged_normal.png", png(32, 32, 16, 2, rows=normal_rows, extra=chunk(b"sRGB", b"\x00")), "ok")
put("images", "png_valid_rgba8.png", png(16, 16, 8, 6), "ok")
put("images", "png_valid_gray8.png", png(16, 16, 8, 0), "any")  # not a normal map
put("images", "png_valid_1x1.png", png(1, 1, 8, 2), "ok")
put("images", "png_named_as.exr", good, "any")

# ---- TIFF (little-endian, hand-written IFDs) -------------------------------------------------
def tiff(w, h, spp=1, bits=8, comp=1, strip=None, strip_count=None, photometric=None, fmt=1, tiles=None,
         first_ifd=None, next_ifd=0, extra_tags=(), data_offset_override=None):
    if strip is None:
        strip = bytes((x * 7 + y * 3) & 255 for y in range(h) for x in range(w * spp * max(1, bits // 8)))
    if photometric is None:
        photometric = 2 if spp >= 3 else 1
    tags = []
    data_off = 8
    tags.append((256, 4, 1, w))
    tags.append((257, 4, 1, h))
    tags.append((258, 3, 1, bits))  # one BitsPerSample value is accepted for all samples by libtiff
    tags.append((259, 3, 1, comp))
    tags.append((262, 3, 1, photometric))
    tags.append((273, 4, 1, data_offset_override if data_offset_override is not None else data_off))
    tags.append((277, 3, 1, spp))
    tags.append((278, 4, 1, h))
    tags.append((279, 4, 1, strip_count if strip_count is not None else len(strip)))
    tags.append((284, 3, 1, 1))
    tags.append((339, 3, 1, fmt))
    tags.extend(extra_tags)
    tags.sort()
    ifd_off = first_ifd if first_ifd is not None else 8 + len(strip) + (len(strip) & 1)
    body = strip + (b"\x00" if len(strip) & 1 else b"")
    ifd = struct.pack("<H", len(tags))
    for tag, typ, cnt, val in tags:
        if typ == 3:
            ifd += struct.pack("<HHIHH", tag, typ, cnt, val, 0)
        else:
            ifd += struct.pack("<HHII", tag, typ, cnt, val)
    ifd += struct.pack("<I", next_ifd if next_ifd >= 0 else 8 + len(body))
    return b"II*\x00" + struct.pack("<I", ifd_off) + body + ifd


good_tif = tiff(32, 32, 3)
put("images", "tif_valid_rgb8.tif", good_tif, "ok")
put("images", "tif_empty.tif", b"", "fail")
put("images", "tif_header_only.tif", b"II*\x00\x08\x00\x00\x00", "fail")
put("images", "tif_lying_16384.tif", tiff(16384, 16384, 1, strip=b"", strip_count=16384 * 16384), "fail")
put("images", "tif_cut_in_half.tif", tiff(64, 64, 3, first_ifd=8, data_offset_override=200)[:6300], "fail")
put("images", "tif_strips_past_eof.tif", tiff(64, 64, 3, strip=b"\x11" * 100, strip_count=64 * 64 * 3), "fail")
zipped = zlib.compress(bytes((x ^ y) & 255 for y in range(128) for x in range(128 * 3)))
put("images", "tif_deflate_valid.tif", tiff(128, 128, 3, comp=8, strip=zipped), "ok")
# A deflate strip cut short but with consistent offsets: OpenImageIO 2.4 decodes the missing
# part as zeros without reporting an error (neither its own nor libtiff's), so relief cannot
# tell; docs/hardening.md lists it as a known limitation.
put("images", "tif_deflate_cut.tif", tiff(128, 128, 3, comp=8, strip=zipped[: len(zipped) // 2]), "any")
put("images", "tif_lzw_garbage.tif", tiff(64, 64, 3, comp=5, strip=bytes(random.Random(3).randrange(256) for _ in range(500))), "fail")
put("images", "tif_unknown_compression.tif", tiff(16, 16, 3, comp=12345), "fail")
put("images", "tif_first_ifd_past_eof.tif", b"II*\x00" + struct.pack("<I", 1 << 30) + b"\x00" * 64, "fail")
put("images", "tif_ifd_loop.tif", tiff(16, 16, 1, next_ifd=-1), "any")
put("images", "tif_zero_width.tif", tiff(0, 16, 1, strip=b""), "fail")
put("images", "tif_zero_bits.tif", tiff(16, 16, 1, bits=0, strip=b"\x00" * 256), "fail")
put("images", "tif_65_channels.tif", tiff(4, 4, 65, strip=b"\x10" * (4 * 4 * 65), photometric=1), "fail")
put("images", "tif_64_channels.tif", tiff(4, 4, 64, strip=b"\x10" * (4 * 4 * 64), photometric=1), "any")
put("images", "tif_64_channels_lying.tif", tiff(4096, 4096, 64, strip=b"", strip_count=4096 * 4096 * 64, photometric=1), "fail")
f32 = lambda vals: b"".join(struct.pack("<f", v) for v in vals)
nan_vals = [float("nan") if (i % 37) == 5 else 0.25 for i in range(16 * 16)]
put("images", "tif_float_nan.tif", tiff(16, 16, 1, bits=32, fmt=3, strip=f32(nan_vals)), "any")
inf_vals = [float("inf") if (i % 41) == 3 else 0.5 for i in range(16 * 16 * 3)]
put("images", "tif_float_inf_rgb.tif", tiff(16, 16, 3, bits=32, fmt=3, strip=f32(inf_vals)), "any")
put("images", "tif_bigendian_garbage.tif", b"MM\x00*" + bytes(random.Random(5).randrange(256) for _ in range(300)), "fail")
put("images", "tif_random_bytes.tif", b"II*\x00" + bytes(random.Random(9).randrange(256) for _ in range(2000)), "fail")
put("images", "tif_strip_count_huge.tif", tiff(16, 16, 1, strip=b"\x01" * 256, strip_count=0xFFFFFFFF), "any")

# ---- OpenEXR (scanline, hand-written header) ------------------------------------------------
def attr(name, typ, data):
    return name.encode() + b"\x00" + typ.encode() + b"\x00" + struct.pack("<i", len(data)) + data


def exr(w, h, channels=("B", "G", "R"), ptype=1, comp=0, pixels=None, cut=None, bad_offsets=False,
        data_window=None, drop_channels_attr=False, header_only=False):
    chl = b"".join(c.encode() + b"\x00" + struct.pack("<iBBBBii", ptype, 0, 0, 0, 0, 1, 1) for c in sorted(channels)) + b"\x00"
    dw = data_window or (0, 0, w - 1, h - 1)
    hdr = b"\x76\x2f\x31\x01" + struct.pack("<I", 2)
    if not drop_channels_attr:
        hdr += attr("channels", "chlist", chl)
    hdr += attr("compression", "compression", bytes([comp]))
    hdr += attr("dataWindow", "box2i", struct.pack("<iiii", *dw))
    hdr += attr("displayWindow", "box2i", struct.pack("<iiii", *dw))
    hdr += attr("lineOrder", "lineOrder", b"\x00")
    hdr += attr("pixelAspectRatio", "float", struct.pack("<f", 1.0))
    hdr += attr("screenWindowCenter", "v2f", struct.pack("<ff", 0, 0))
    hdr += attr("screenWindowWidth", "float", struct.pack("<f", 1.0))
    hdr += b"\x00"
    if header_only:
        return hdr
    size = 2 if ptype == 1 else 4
    nch = len(channels)
    line_bytes = w * nch * size
    table_off = len(hdr)
    first = table_off + 8 * h
    offsets, lines = [], b""
    for y in range(h):
        offsets.append(first + len(lines))
        if pixels is not None:
            row = pixels(y)
        else:
            row = b"".join(struct.pack("<e", 0.25 + 0.001 * (x + y)) for _ in range(nch) for x in range(w)) if ptype == 1 else \
                b"".join(struct.pack("<f", 0.25 + 0.001 * (x + y)) for _ in range(nch) for x in range(w))
        lines += struct.pack("<ii", y, line_bytes) + row
    if bad_offsets:
        offsets = [1 << 40 for _ in offsets]
    data = hdr + b"".join(struct.pack("<Q", o) for o in offsets) + lines
    return data[:cut] if cut else data


good_exr = exr(32, 32)
put("images", "exr_valid_half.exr", good_exr, "ok")
put("images", "exr_empty.exr", b"", "fail")
put("images", "exr_magic_only.exr", b"\x76\x2f\x31\x01", "fail")
put("images", "exr_header_only_16384.exr", exr(16384, 16384, ("A", "B", "G", "R"), header_only=True), "fail")
put("images", "exr_lying_zip_16384.exr", exr(16384, 16384, comp=3, header_only=True) + b"\x00" * 64, "fail")
put("images", "exr_cut_in_half.exr", good_exr[: len(good_exr) // 2], "fail")
put("images", "exr_offsets_past_eof.exr", exr(32, 32, bad_offsets=True), "fail")
put("images", "exr_inverted_window.exr", exr(8, 8, data_window=(10, 10, 0, 0), header_only=True) + b"\x00" * 256, "fail")
put("images", "exr_huge_window.exr", exr(8, 8, data_window=(-(1 << 30), -(1 << 30), 1 << 30, 1 << 30), header_only=True), "fail")
put("images", "exr_unknown_compression.exr", exr(8, 8, comp=200), "fail")
put("images", "exr_no_channels.exr", exr(8, 8, drop_channels_attr=True), "fail")
put("images", "exr_garbage_after_magic.exr", b"\x76\x2f\x31\x01" + bytes(random.Random(13).randrange(256) for _ in range(1000)), "fail")
put("images", "exr_64_channels.exr", exr(4, 4, tuple(f"c{i:02d}" for i in range(64))), "any")
put("images", "exr_65_channels.exr", exr(4, 4, tuple(f"c{i:02d}" for i in range(65))), "fail")
def nan_rows(y):
    return b"".join(struct.pack("<f", float("nan") if (x + y) % 5 == 0 else 0.5) for _ in range(3) for x in range(16))
put("images", "exr_float_nan.exr", exr(16, 16, ptype=2, pixels=nan_rows), "any")
def inf_rows(y):
    return b"".join(struct.pack("<f", float("-inf") if x == y else 0.5) for _ in range(3) for x in range(16))
put("images", "exr_float_inf.exr", exr(16, 16, ptype=2, pixels=inf_rows), "any")
put("images", "exr_named_as.png", good_exr, "any")

# ---- other formats -------------------------------------------------------------------------
def bmp(w, h, data_len=None):
    row = (w * 3 + 3) & ~3
    size = min(row * abs(h), 0xFFFFFFFF)
    px = b"\x40" * (size if data_len is None else data_len)
    return b"BM" + struct.pack("<IHHI", 54 + len(px), 0, 0, 54) + struct.pack("<IiiHHIIiiII", 40, w, h, 1, 24, 0, size, 2835, 2835, 0, 0) + px


put("images", "bmp_valid.bmp", bmp(8, 8), "ok")
put("images", "bmp_lying_30000.bmp", bmp(30000, 30000, data_len=16), "fail")
put("images", "bmp_cut.bmp", bmp(64, 64)[:2000], "fail")
put("images", "bmp_negative_height_huge.bmp", bmp(60000, -60000, data_len=16), "fail")
def tga(w, h, data_len=None):
    px = b"\x80" * (w * h * 3 if data_len is None else data_len)
    return struct.pack("<BBBHHBHHHHBB", 0, 0, 2, 0, 0, 0, 0, 0, w, h, 24, 0) + px
put("images", "tga_valid.tga", tga(8, 8), "ok")
put("images", "tga_lying_65535.tga", tga(65535, 65535, data_len=8), "fail")
put("images", "tga_cut.tga", tga(64, 64)[:1000], "fail")
put("images", "hdr_lying_16384.hdr", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 16384 +X 16384\n" + b"\x02\x02\x40\x00", "fail")
put("images", "hdr_header_only.hdr", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n", "fail")
put("images", "jpg_random_bytes.jpg", b"\xff\xd8\xff\xe0" + bytes(random.Random(17).randrange(256) for _ in range(800)), "fail")
put("images", "jpg_soi_only.jpg", b"\xff\xd8", "fail")

# ---- meshes ---------------------------------------------------------------------------------
quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n"
put("meshes", "obj_valid_quad.obj", quad.encode(), "ok")
put("meshes", "obj_valid_crlf.obj", quad.replace("\n", "\r\n").encode(), "ok")
put("meshes", "obj_huge_coordinates.obj", quad.replace("v 1 ", "v 1e30 ").replace("1 0\nv 0 1", "1e30 0\nv 0 1e30").encode(), "any")
put("meshes", "obj_coordinate_overflow.obj", quad.replace("v 1 0 0", "v 1e39 0 0").encode(), "fail")
put("meshes", "obj_denormal_triangle.obj", b"v 0 0 0\nv 1e-40 0 0\nv 0 1e-40 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n", "any")
put("meshes", "obj_uv_nan.obj", quad.replace("vt 1 1", "vt nan 1").encode(), "fail")
put("meshes", "obj_normal_zero.obj", quad.replace("vn 0 0 1", "vn 0 0 0").encode(), "any")
put("meshes", "obj_index_overflow.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n", "fail")
put("meshes", "obj_index_far_negative.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -100\n", "fail")
put("meshes", "obj_polygon_4000_corners.obj",
    ("".join(f"v {__import__('math').cos(i / 636.6):.6f} {__import__('math').sin(i / 636.6):.6f} 0\n" for i in range(4000)) +
     "".join(f"vt {0.5 + 0.5 * __import__('math').cos(i / 636.6):.6f} {0.5 + 0.5 * __import__('math').sin(i / 636.6):.6f}\n" for i in range(4000)) +
     "f " + " ".join(f"{i + 1}/{i + 1}" for i in range(4000)) + "\n").encode(), "any")
put("meshes", "obj_long_comment_line.obj", b"#" + b"x" * (1 << 18) + b"\n" + quad.encode(), "ok")
put("meshes", "obj_binary_garbage.obj", bytes(random.Random(19).randrange(256) for _ in range(3000)), "fail")
put("meshes", "obj_nul_bytes.obj", quad.encode()[:40] + b"\x00" * 20 + quad.encode()[40:], "fail")
put("meshes", "obj_no_uvs.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "any")
put("meshes", "obj_empty.obj", b"", "fail")
put("meshes", "obj_only_comments.obj", b"# nothing\n# here\n", "fail")
put("meshes", "obj_mtllib_missing.obj", b"mtllib /nonexistent/x.mtl\nusemtl m\n" + quad.encode(), "ok")
put("meshes", "obj_vertex_missing_coordinate.obj", b"v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "fail")
put("meshes", "obj_inf_normal.obj", quad.replace("vn 0 0 1", "vn inf 0 1").encode(), "fail")
def ply_header(fmt, nv, nf, extra=""):
    return (f"ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\nproperty float z\n"
            f"element face {nf}\nproperty list uchar int vertex_indices\n{extra}end_header\n").encode()
put("meshes", "ply_vertex_count_4e9.ply", ply_header("binary_little_endian", 4000000000, 1) + b"\x00" * 64, "fail")
put("meshes", "ply_negative_count.ply", ply_header("ascii", -5, 1) + b"0 0 0\n", "fail")
put("meshes", "ply_binary_cut.ply", ply_header("binary_little_endian", 3, 1) + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)[:20], "fail")
put("meshes", "ply_list_count_255_cut.ply", ply_header("binary_little_endian", 3, 1) + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + b"\xff" + b"\x00" * 12, "fail")
put("meshes", "ply_bad_format.ply", b"ply\nformat ascii 2.0\nelement vertex 0\nend_header\n", "fail")
put("meshes", "ply_no_end_header.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n" + b"0\n" * 3, "fail")
put("meshes", "ply_face_list_uint_huge.ply",
    b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    b"element face 1\nproperty list uint int vertex_indices\nend_header\n" + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<I", 0xFFFFFFFF), "fail")
put("meshes", "ply_big_endian_garbage.ply", ply_header("binary_big_endian", 3, 1) + bytes(random.Random(23).randrange(256) for _ in range(40)), "any")
put("meshes", "ply_valid_ascii.ply", ply_header("ascii", 3, 1, "") + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "any")
put("meshes", "off_huge_counts.off", b"OFF\n1000000000 1 0\n0 0 0\n", "fail")
put("meshes", "off_negative_counts.off", b"OFF\n-3 -1 0\n", "fail")
put("meshes", "off_face_index_huge.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 4000000000\n", "fail")
put("meshes", "stl_binary_lying_count.stl", b"\x00" * 80 + struct.pack("<I", 4000000000) + b"\x00" * 50, "fail")
put("meshes", "stl_ascii_cut.stl", b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0", "fail")
put("meshes", "stl_empty.stl", b"", "fail")
put("meshes", "stl_nan_vertex.stl", b"\x00" * 80 + struct.pack("<I", 1) + struct.pack("<12fH", 0, 0, 1, float("nan"), 0, 0, 1, 0, 0, 0, 1, 0, 0), "fail")

# ---- batch manifests (read by relief batch) ----------------------------------------------------
put("manifests", "empty.json", b"", "fail")
put("manifests", "not_json.json", b"jobs: [bake]\n", "fail")
put("manifests", "truncated.json", b'{"jobs": [{"kind": "bake", "height": "h.png", "output": "n.png"', "fail")
put("manifests", "deep_nesting.json", b"[" * 20000 + b"]" * 20000, "fail")
put("manifests", "huge_number.json", b'{"jobs": [{"kind": "bake", "height": "h.png", "output": "n.png", "size": 1e999}]}', "fail")
put("manifests", "nan_literal.json", b'{"jobs": [{"kind": "bake", "height": "h.png", "output": "n.png", "scale": NaN}]}', "fail")
put("manifests", "jobs_not_a_list.json", b'{"jobs": "bake everything"}', "fail")
put("manifests", "unknown_kind.json", b'{"jobs": [{"kind": "explode", "output": "x.png"}]}', "fail")
put("manifests", "missing_output.json", b'{"jobs": [{"kind": "bake", "height": "h.png"}]}', "fail")
put("manifests", "size_fraction.json", b'{"jobs": [{"kind": "bake", "height": "h.png", "output": "n.png", "size": 64.7}]}', "fail")
put("manifests", "utf16_bom.json", "\ufeff{\"jobs\": []}".encode("utf-16"), "fail")
put("manifests", "invalid_utf8.json", b'{"jobs": [{"kind": "bake", "height": "\xff\xfe.png", "output": "n.png"}]}', "fail")
put("manifests", "nul_byte.json", b'{"jobs": [\x00]}', "fail")
# the input the next manifest's bake would overwrite (not itself in EXPECT)
with open(os.path.join(OUT, "manifests", "same.png"), "wb") as f:
    f.write(png(8, 8, 16, 0))
put("manifests", "output_over_input.json", b'{"jobs": [{"kind": "bake", "height": "same.png", "output": "same.png"}]}', "fail")

with open(os.path.join(OUT, "EXPECT"), "w") as f:
    f.write("# file verdict (scripts/make_hostile_corpus.py writes this; see its docstring)\n")
    f.write("\n".join(sorted(expect)) + "\n")
print(f"{len(expect)} files in {OUT}")

# ---- libFuzzer seeds (fuzz/corpus/<target>/): the small corpus files, each prefixed with the
# byte fuzz/fuzz_input_file.h maps to its extension --------------------------------------------
SEL = {".png": 0, ".exr": 1, ".tif": 2, ".bmp": 3, ".tga": 4, ".hdr": 5, ".jpg": 6, ".pgm": 7}
FUZZ = os.path.join(os.path.dirname(__file__), "..", "fuzz", "corpus")
n_seeds = 0
for line in expect:
    rel = line.split()[0]
    kind, name = rel.split("/", 1)
    ext = os.path.splitext(name)[1]
    with open(os.path.join(OUT, rel), "rb") as f:
        data = f.read()
    if len(data) > 16384:
        continue
    targets = []
    if kind == "images" and ext in SEL:
        targets = [("fuzz_image", bytes([SEL[ext]]) + data), ("fuzz_bake_height", bytes([SEL[ext]]) + data)]
    elif kind == "meshes" and ext in (".obj", ".ply"):
        targets = [("fuzz_mesh", data)]
    for t, blob in targets:
        d = os.path.join(FUZZ, t)
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, name), "wb") as f:
            f.write(blob)
        n_seeds += 1
print(f"{n_seeds} fuzz seeds in {FUZZ}")
