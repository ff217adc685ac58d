# Bake Cycles CPU ambient occlusion from a high poly to a low poly's UVs, for comparison
# with `relief bake --maps ao` (scripts/bench-blender-ao.sh). A bench-only tool: relief
# does not need Blender.
#
#   blender -b --factory-startup --python scripts/blender/ao_bake.py -- \
#       LOW.obj HIGH.ply OUT.png SIZE SAMPLES DISTANCE [THREADS [EXTRUSION]]
#
# DISTANCE is the AO distance in world units (relief's log prints the one it used).
# EXTRUSION is the cage offset (front distance) in world units; the ray reaches as far
# behind the low poly as in front of it, as relief's auto-cage does (default 0.0690851,
# what relief derives for the demo's bumpy sphere). THREADS defaults to 2.
#
# What it takes care of, and why:
# * Axes. Blender's OBJ importer turns a Y-up file into Blender's Z-up frame by default
#   (forward -Z, up Y); the PLY importer (io_mesh_ply, 3.4) converts nothing. relief
#   reads both files in their own coordinates, so the OBJ is imported with forward Y,
#   up Z (no conversion), and the script checks that the two meshes' world boxes agree.
# * Shading normals. The 3.4 PLY importer drops the vertex normals (import_ply.py:
#   "TODO import normals") and leaves the faces flat. The script reads the file's normals
#   itself and sets them as custom normals on the smooth-shaded high poly, so the AO
#   hemisphere is around the interpolated file normal, as relief's (--high-patch flat) is.
#   (On the bumpy sphere this changes 0.00001 of the mean AO against Blender's own
#   smooth normals; without normals in the file, Blender's are used.)
# * The black bake. --factory-startup brings the default Cube, 2 units across, centred on
#   the origin: it encloses the unit-radius demo assets, so every AO ray from the high poly
#   meets its inner faces within a few tenths of a unit (the AO distance is 1.73) and the
#   map comes out black (measured: 1,729 of 65,536 texels nonzero at 256²), while a normal
#   bake, which casts no secondary rays, is unaffected. The script starts from an empty
#   scene. (The active low poly itself is not in the way: Blender hides it from the bake's
#   rays; making it invisible to every ray type changes no byte of the map.)
# * Raw values. The image is a float buffer tagged Non-Color, so the bake writes the AO
#   fraction unchanged and saving it to a 16-bit PNG applies no view transform (Filmic),
#   look or sRGB curve; the script checks the saved file against the buffer.

import math
import struct
import sys
import time
import zlib

import bpy
from mathutils import Vector


def fail(message):
    print(f"ao_bake.py: error: {message}", file=sys.stderr)
    sys.stdout.flush()
    sys.stderr.flush()
    # sys.exit inside --python only ends the script; os._exit ends Blender with the code.
    import os
    os._exit(1)


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) < 6 or len(argv) > 8:
        fail("usage: blender -b --factory-startup --python ao_bake.py -- "
             "LOW.obj HIGH.ply OUT.png SIZE SAMPLES DISTANCE [THREADS [EXTRUSION]]")
    low, high, out = argv[0], argv[1], argv[2]
    try:
        size = int(argv[3])
        samples = int(argv[4])
        distance = float(argv[5])
        threads = int(argv[6]) if len(argv) > 6 else 2
        extrusion = float(argv[7]) if len(argv) > 7 else 0.0690851
    except ValueError as e:
        fail(f"bad number in the arguments: {e}")
    if not (1 <= size <= 16384):
        fail(f"SIZE {size} is outside 1..16384")
    if not (1 <= samples <= 1 << 20):
        fail(f"SAMPLES {samples} is outside 1..1048576")
    if not (distance > 0.0):
        fail(f"DISTANCE {distance} must be positive")
    if not (1 <= threads <= 1024):
        fail(f"THREADS {threads} is outside 1..1024")
    if not (extrusion > 0.0):
        fail(f"EXTRUSION {extrusion} must be positive")
    return low, high, out, size, samples, distance, threads, extrusion


def import_one(op, path, **kwargs):
    import os
    if not os.path.isfile(path):
        fail(f"{path}: no such file")
    before = set(bpy.data.objects)
    result = op(filepath=path, **kwargs)
    if "FINISHED" not in result:
        fail(f"{path}: Blender's importer failed ({result})")
    new = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    if len(new) != 1:
        fail(f"{path}: expected one mesh object, the importer made {len(new)}")
    return new[0]


def world_box(obj):
    m = obj.matrix_world
    lo = [float("inf")] * 3
    hi = [float("-inf")] * 3
    for v in obj.data.vertices:
        p = m @ v.co
        for i in range(3):
            lo[i] = min(lo[i], p[i])
            hi[i] = max(hi[i], p[i])
    return lo, hi


def check_alignment(low, high):
    # The bumpy sphere's bumps stick out of the low poly by a few hundredths, so the boxes
    # agree to well under the ray reach; a swapped or negated axis would move them by the
    # box's size on a non-symmetric asset, and a rotated OBJ import shows in matrix_world.
    lo_l, hi_l = world_box(low)
    lo_h, hi_h = world_box(high)
    diag = sum((hi_l[i] - lo_l[i]) ** 2 for i in range(3)) ** 0.5
    worst = max(max(abs(lo_l[i] - lo_h[i]), abs(hi_l[i] - hi_h[i])) for i in range(3))
    fmt = lambda v: "(" + ", ".join(f"{x:.4f}" for x in v) + ")"
    print(f"ao_bake.py: low box {fmt(lo_l)}..{fmt(hi_l)}, high box {fmt(lo_h)}..{fmt(hi_h)}, "
          f"largest corner difference {worst:.4f} (low diagonal {diag:.4f})")
    if worst > 0.25 * diag:
        fail("the low and high poly do not line up (boxes differ by more than 25% of the "
             "diagonal): axis conventions?")
    for obj in (low, high):
        if any(abs(obj.matrix_world[i][j] - (1.0 if i == j else 0.0)) > 1e-6
               for i in range(4) for j in range(4)):
            fail(f"{obj.name}: the importer gave it a transform {obj.matrix_world}; "
                 "expected the file's own coordinates")


def first_file_vertices(path, count):
    """The first vertices of an OBJ or a PLY (ascii or binary little-endian, x y z first,
    as float) in the file's own coordinates, or None for a layout this check does not read."""
    points = []
    if path.lower().endswith(".obj"):
        with open(path, "r", errors="replace") as f:
            for line in f:
                if line.startswith("v "):
                    points.append(tuple(float(t) for t in line.split()[1:4]))
                    if len(points) == count:
                        break
        return points
    if path.lower().endswith(".ply"):
        return ply_vertex_properties(path, ("x", "y", "z"), count)
    return None


def ply_vertex_properties(path, names, count=None):
    """The named per-vertex float properties of a PLY (ascii or binary little-endian, every
    vertex property a float), for the first `count` vertices or all, or None if the file
    has another layout or lacks a property."""
    with open(path, "rb") as f:
        header = []
        while True:
            line = f.readline()
            if not line:
                return None
            header.append(line.decode("ascii", "replace").split())
            if header[-1] == ["end_header"]:
                break
        fmt = next((h[1] for h in header if h and h[0] == "format"), None)
        props, in_vertex, vertices, first = [], False, 0, True
        for h in header:
            if h and h[0] == "element":
                in_vertex = h[1] == "vertex"
                if in_vertex:
                    if not first:
                        return None  # the vertices are not the first element
                    vertices = int(h[2])
                first = False
            elif h and h[0] == "property" and in_vertex:
                props.append((h[1], h[-1]))
        if any(p[0] not in ("float", "float32") for p in props):
            return None
        index = [next((i for i, p in enumerate(props) if p[1] == n), None) for n in names]
        if None in index:
            return None
        n = vertices if count is None else min(count, vertices)
        if fmt == "binary_little_endian":
            record = struct.Struct("<" + "f" * len(props))
            data = f.read(record.size * n)
            if len(data) != record.size * n:
                return None
            return [tuple(r[i] for i in index) for r in record.iter_unpack(data)]
        if fmt == "ascii":
            out = []
            for _ in range(n):
                values = f.readline().split()
                out.append(tuple(float(values[i]) for i in index))
            return out
        return None


def check_file_coordinates(obj, path):
    # Each of the file's first vertices must be a vertex of the imported object, in world
    # space, unmoved: an axis conversion (the OBJ importer's default turns Y up into Z up)
    # would move them. On the demo sphere a turned low poly still lines up with the high
    # poly, so the boxes alone cannot tell; the UVs would then lie on the wrong bumps.
    from mathutils import kdtree
    points = first_file_vertices(path, 200)
    if points is None:
        print(f"ao_bake.py: {path}: layout not checked against the file's coordinates")
        return
    tree = kdtree.KDTree(len(obj.data.vertices))
    m = obj.matrix_world
    for i, v in enumerate(obj.data.vertices):
        tree.insert(m @ v.co, i)
    tree.balance()
    worst = max(tree.find(p)[2] for p in points)
    print(f"ao_bake.py: {path}: first {len(points)} file vertices found in the imported mesh, "
          f"largest distance {worst:.2e}")
    if worst > 1e-5:
        fail(f"{path}: the imported mesh does not keep the file's coordinates "
             f"(a vertex moved by {worst:.4f}): axis conversion?")


def read_png16_gray(path):
    """Reads back the PNG this script saved (8 or 16 bit, any colour type without palette),
    returning the first channel of each pixel as floats in [0, 1]; enough to check that the
    file holds the raw buffer."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(f"{path}: not a PNG")
    pos, idat, ihdr = 8, [], None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        pos += 12 + length
    w, h, depth, ctype, _, _, interlace = ihdr
    if interlace != 0 or ctype == 3:
        fail(f"{path}: unexpected PNG layout (interlaced or palette)")
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[ctype]
    bpp = channels * depth // 8
    stride = w * bpp
    raw = zlib.decompress(b"".join(idat))
    prev = bytearray(stride)
    rows = []
    for y in range(h):
        ftype = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if ftype == 1:
                line[i] = (line[i] + a) & 255
            elif ftype == 2:
                line[i] = (line[i] + b) & 255
            elif ftype == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append(bytes(line))
        prev = line
    scale = 65535.0 if depth == 16 else 255.0
    out = []
    for line in rows:
        for x in range(w):
            o = x * bpp
            v = (line[o] << 8 | line[o + 1]) if depth == 16 else line[o]
            out.append(v / scale)
    return w, h, depth, out


def main():
    low_path, high_path, out_path, size, samples, distance, threads, extrusion = parse_args()
    t_start = time.perf_counter()

    # An empty scene: --factory-startup brings a cube, a light and a camera.
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)

    low = import_one(bpy.ops.wm.obj_import, low_path, forward_axis="Y", up_axis="Z")
    high = import_one(bpy.ops.import_mesh.ply, high_path)
    check_file_coordinates(low, low_path)
    check_file_coordinates(high, high_path)
    check_alignment(low, high)
    if not low.data.uv_layers:
        fail(f"{low_path}: the low poly has no UVs")
    high.data.polygons.foreach_set("use_smooth", [True] * len(high.data.polygons))
    # The file's vertex normals, which relief interpolates (--high-patch flat), as Blender's
    # custom normals: the importer keeps the file's vertex order (checked).
    normals = ply_vertex_properties(high_path, ("nx", "ny", "nz"))
    if normals is not None and len(normals) == len(high.data.vertices):
        head = ply_vertex_properties(high_path, ("x", "y", "z"), 200)
        if max((high.data.vertices[i].co - Vector(p)).length for i, p in enumerate(head)) > 1e-6:
            fail(f"{high_path}: the importer reordered the vertices; cannot attach the normals")
        high.data.use_auto_smooth = True
        high.data.auto_smooth_angle = math.pi
        high.data.normals_split_custom_set_from_vertices(normals)
        normal_source = "the file's vertex normals"
    else:
        normal_source = "Blender's vertex normals (the file has none, or a layout not read here)"
    high.data.update()
    print(f"ao_bake.py: low {len(low.data.polygons)} faces, high {len(high.data.polygons)} "
          f"faces, shaded smooth with {normal_source}")

    image = bpy.data.images.new("ao", width=size, height=size, alpha=False, float_buffer=True,
                                is_data=True)
    image.colorspace_settings.name = "Non-Color"
    material = bpy.data.materials.new("bake_target")
    material.use_nodes = True
    node = material.node_tree.nodes.new("ShaderNodeTexImage")
    node.image = image
    material.node_tree.nodes.active = node
    low.data.materials.clear()
    low.data.materials.append(material)

    scene = bpy.context.scene
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    scene.world.light_settings.distance = distance  # the AO distance Cycles' AO bake uses
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_adaptive_sampling = False
    # The AO pass needs no path beyond its first hit; with the default 12 bounces Cycles
    # still traces each sample's diffuse bounce. Same bytes; less bake time at 256^2, 64
    # samples (8.3 vs 10.1 s and 7.2 vs 9.8 s), within the load's noise at 2048^2.
    scene.cycles.max_bounces = 0
    scene.cycles.use_denoising = False
    scene.cycles.bake_type = "AO"
    scene.render.threads_mode = "FIXED"
    scene.render.threads = threads
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    bake = scene.render.bake
    bake.use_selected_to_active = True
    bake.use_cage = False
    bake.cage_extrusion = extrusion
    bake.max_ray_distance = 2.0 * extrusion  # from the cage: extrusion in front + as much behind
    bake.margin = 16
    bake.margin_type = "EXTEND"
    bake.use_clear = True
    bake.target = "IMAGE_TEXTURES"

    bpy.ops.object.select_all(action="DESELECT")
    high.select_set(True)
    low.select_set(True)
    bpy.context.view_layer.objects.active = low

    t_bake = time.perf_counter()
    result = bpy.ops.object.bake(type="AO")
    bake_seconds = time.perf_counter() - t_bake
    if "FINISHED" not in result:
        fail(f"Cycles' AO bake did not finish ({result})")

    # The buffer: AO in r = g = b. Statistics over the texels the bake wrote (alpha is 1
    # everywhere for use_clear; the unbaked background is 0 after clearing to black).
    pixels = [0.0] * (size * size * 4)
    image.pixels.foreach_get(pixels)
    ao = pixels[0::4]
    written = [v for v in ao if v > 0.0]
    mean = sum(written) / len(written) if written else float("nan")
    print(f"ao_bake.py: {len(written)} of {size * size} texels nonzero, mean AO there {mean:.4f}, "
          f"min {min(ao):.4f}, max {max(ao):.4f}")

    t_save = time.perf_counter()
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "BW"
    scene.render.image_settings.color_depth = "16"
    scene.render.image_settings.compression = 15
    image.file_format = "PNG"
    image.filepath_raw = out_path
    # save_render writes with the scene's format settings (16-bit grey) and, for a Non-Color
    # float image, no colour transform; checked below.
    image.save_render(out_path, scene=scene)
    save_seconds = time.perf_counter() - t_save

    if size <= 512:
        w, h, depth, back = read_png16_gray(out_path)
        if (w, h) != (size, size) or depth != 16:
            fail(f"{out_path}: saved as {w}x{h} {depth}-bit, expected {size}x{size} 16-bit")
        # PNG rows run top to bottom, Blender's buffer bottom to top.
        worst = 0.0
        for y in range(size):
            for x in range(size):
                worst = max(worst, abs(back[(size - 1 - y) * size + x] -
                                       min(max(ao[y * size + x], 0.0), 1.0)))
        print(f"ao_bake.py: saved PNG vs float buffer: largest difference {worst:.6f}")
        if worst > 1.0 / 65535.0 * 1.5:
            fail(f"{out_path}: the saved values are not the raw AO (a colour transform?)")

    print(f"ao_bake.py: bake {bake_seconds:.2f} s (bpy.ops.object.bake, {samples} samples, "
          f"{size}x{size}, {threads} threads, AO distance {distance}), save {save_seconds:.2f} s, "
          f"script {time.perf_counter() - t_start:.2f} s")
    print(f"ao_bake.py: wrote {out_path}")


main()
