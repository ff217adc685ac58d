#!/usr/bin/env python3
"""Compare two one-channel AO maps over the texels a relief mask marks as baked.

    scripts/compare_ao.py A.png B.png MASK.png [LABEL]

A and B: same-size grey images (any depth oiiotool reads; the first channel is used), values
in [0, 1]. MASK: relief's `--maps mask` (255 baked, 128 covered but missed, 0 outside the
islands); only texels with mask 255 are compared, so padding and the background, which the
two bakers fill differently, do not count. Prints the mean and 95th percentile of |A - B|,
the mean of A - B, and both means. Needs oiiotool (openimageio-tools), no numpy: the values
are read from `oiiotool --dumpdata`.
"""
import array
import subprocess
import sys


def fail(message):
    print(f"compare_ao: {message}", file=sys.stderr)
    sys.exit(1)


def read_values(path):
    """Width, height, the depth's largest value and the first channel's integer values, in
    row order, from `oiiotool --dumpdata` (its "Pixel (x, y): v ..." lines). (OIIO 2.4's
    16-bit PNM output is not usable for this: it came out scrambled.)"""
    r = subprocess.run(["oiiotool", "--dumpdata", path], capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{path}: oiiotool could not read it: {r.stderr.strip()}")
    lines = r.stdout.splitlines()
    head = lines[0].split(":", 1)[1].split(",")  # " 512 x  512", " 1 channel", " uint16 png"
    w, h = (int(t) for t in head[0].split("x"))
    fmt = head[2].split()[0]
    maxval = {"uint8": 255, "uint16": 65535}.get(fmt)
    if maxval is None:
        fail(f"{path}: {fmt} samples; expected an 8- or 16-bit image")
    values = array.array("H")
    for line in lines[1:]:
        values.append(int(line.split(": ", 1)[1].split(None, 1)[0]))
    if len(values) != w * h:
        fail(f"{path}: read {len(values)} values, expected {w}x{h}")
    return w, h, maxval, values


def main():
    if len(sys.argv) not in (4, 5):
        fail("usage: compare_ao.py A.png B.png MASK.png [LABEL]")
    a_path, b_path, m_path = sys.argv[1:4]
    label = sys.argv[4] if len(sys.argv) == 5 else f"{a_path} vs {b_path}"
    wa, ha, maxa, a = read_values(a_path)
    wb, hb, maxb, b = read_values(b_path)
    wm, hm, maxm, m = read_values(m_path)
    if maxm != 255:
        fail(f"{m_path}: expected relief's 8-bit mask")
    if (wa, ha) != (wb, hb) or (wa, ha) != (wm, hm):
        fail(f"sizes differ: {a_path} {wa}x{ha}, {b_path} {wb}x{hb}, {m_path} {wm}x{hm}")
    if maxa != maxb:
        fail("the two maps were read at different depths")
    # |A - B| in units of 1/maxval, counted per value for an exact percentile.
    hist = [0] * (maxa + 1)
    n = sum_a = sum_b = sum_d = 0
    for i in range(len(m)):
        if m[i] == 255:
            x, y = a[i], b[i]
            sum_a += x
            sum_b += y
            d = x - y
            sum_d += d
            hist[d if d >= 0 else -d] += 1
            n += 1
    if n == 0:
        fail(f"{m_path}: no texel is marked baked (255)")
    rank = 0.95 * n
    acc, p95 = 0, maxa
    for v, c in enumerate(hist):
        acc += c
        if acc >= rank:
            p95 = v
            break
    mean_abs = sum(v * c for v, c in enumerate(hist)) / n
    s = float(maxa)
    print(f"{label}: {n} baked texels of {wa}x{ha}; mean A {sum_a / n / s:.5f}, mean B "
          f"{sum_b / n / s:.5f}; |A-B| mean {mean_abs / s:.5f}, 95th percentile {p95 / s:.5f}, "
          f"max {max(v for v, c in enumerate(hist) if c) / s:.5f}; mean A-B {sum_d / n / s:+.5f}")


main()
