#!/usr/bin/env python3
"""Converts a triangle mesh to a GLB that gbshade loads (POSITION and u32 indices; gbshade
computes area-weighted normals). Standard library only.

Reads: ASCII or binary little-endian PLY (vertex x, y, z; face vertex_indices lists,
fan-triangulated), optionally gzipped; ASCII OFF (OFF, COFF, NOFF..., `#` comments and blank
lines anywhere, polygons fan-triangulated, per-face colours ignored); and the JavaScript
modules of the npm mesh packages (`exports.positions = [...]; exports.cells = [...]`, e.g.
the package `bunny`).

--front AXIS (x, -x, z or -z) names the input's front, the side a viewer should see first:
the mesh is turned about its vertical (+Y) axis, a proper rotation that keeps the winding,
so that this side faces +Z, glTF's front (gbshade's default camera looks at it). Without
it the mesh keeps its own axes (its front already +Z).

--triangles N refines the mesh to exactly N triangles without changing its shape (for the
stand-ins of the paper's Table 1 models, whose meshes are not public): midpoint 1->4
subdivision of every triangle while 4x the count still fits, then longest-edge bisection
(see `refine_to`) for the rest.

Usage: tools/mesh2glb.py [--front AXIS] [--triangles N] INPUT OUTPUT.glb
"""
import gzip
import json
import re
import struct
import sys


def read_ply(data):
    header_end = data.index(b"end_header") + len(b"end_header")
    while data[header_end:header_end + 1] in (b"\r", b"\n"):
        header_end += 1
    header = data[:header_end].decode("ascii").splitlines()
    fmt = next(l.split()[1] for l in header if l.startswith("format"))
    elements = []  # (name, count, [(type, name) or ("list", count_type, item_type, name)])
    for line in header:
        words = line.split()
        if words[:1] == ["element"]:
            elements.append((words[1], int(words[2]), []))
        elif words[:1] == ["property"]:
            elements[-1][2].append(tuple(words[1:]))
    body = data[header_end:]
    codes = {"char": "b", "uchar": "B", "int8": "b", "uint8": "B", "short": "h", "ushort": "H",
             "int16": "h", "uint16": "H", "int": "i", "uint": "I", "int32": "i", "uint32": "I",
             "float": "f", "float32": "f", "double": "d", "float64": "d"}
    if fmt == "ascii":
        tokens = iter(body.split())
        read = lambda kind: float(next(tokens))
    elif fmt == "binary_little_endian":
        offset = [0]

        def read(kind):
            value = struct.unpack_from("<" + codes[kind], body, offset[0])[0]
            offset[0] += struct.calcsize(codes[kind])
            return value
    else:
        sys.exit("unsupported PLY format: " + fmt)
    positions, faces = [], []
    for name, count, props in elements:
        for _ in range(count):
            values = {}
            for prop in props:
                if prop[0] == "list":
                    n = int(read(prop[1]))
                    values[prop[3]] = [int(read(prop[2])) for _ in range(n)]
                else:
                    values[prop[1]] = read(prop[0])
            if name == "vertex":
                positions.append((values["x"], values["y"], values["z"]))
            elif name == "face":
                faces.append(values.get("vertex_indices") or values.get("vertex_index"))
    triangles = [(f[0], f[i], f[i + 1]) for f in faces for i in range(1, len(f) - 1)]
    return positions, triangles


def read_off(text):
    # Comments run from '#' to the end of the line; blank lines carry no tokens. Tokens are
    # consumed line by line because a face line may end with colour values to be skipped.
    lines = []
    for line in text.splitlines():
        words = line.split("#", 1)[0].split()
        if words:
            lines.append(words)
    if not lines or not lines[0][0].endswith("OFF"):
        sys.exit("not an OFF file (no OFF header)")
    header = lines[0]
    if header[0] not in ("OFF", "COFF", "NOFF", "CNOFF", "STOFF"):
        sys.exit("unsupported OFF variant: " + header[0])
    rest = lines[1:]
    counts = header[1:] if len(header) > 1 else (rest.pop(0) if rest else [])
    if len(counts) < 2:
        sys.exit("OFF header: expected vertex and face counts")
    n_vertices, n_faces = int(counts[0]), int(counts[1])
    if len(rest) < n_vertices + n_faces:
        sys.exit("OFF file truncated: %d vertices and %d faces announced, %d lines found"
                 % (n_vertices, n_faces, len(rest)))
    positions = []
    for words in rest[:n_vertices]:
        if len(words) < 3:
            sys.exit("OFF vertex line with fewer than 3 coordinates: " + " ".join(words))
        positions.append((float(words[0]), float(words[1]), float(words[2])))
    triangles = []
    for words in rest[n_vertices:n_vertices + n_faces]:
        n = int(words[0])
        if len(words) < 1 + n or n < 3:
            sys.exit("OFF face line malformed: " + " ".join(words))
        f = [int(w) for w in words[1:1 + n]]
        triangles.extend((f[0], f[i], f[i + 1]) for i in range(1, n - 1))
    return positions, triangles


def subdivide_1to4(positions, triangles):
    """Midpoint subdivision of every triangle into four; the midpoint of an edge is shared
    by both of its triangles, so the result has no T-junctions."""
    positions = list(positions)
    midpoint = {}

    def mid(a, b):
        key = (a, b) if a < b else (b, a)
        if key not in midpoint:
            pa, pb = positions[a], positions[b]
            midpoint[key] = len(positions)
            positions.append(tuple((pa[k] + pb[k]) / 2 for k in range(3)))
        return midpoint[key]

    out = []
    for a, b, c in triangles:
        ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
        out.extend([(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)])
    return positions, out


def bisect_longest(positions, triangles, target):
    """Splits edges at their midpoints, longest first, until there are exactly `target`
    triangles. Every triangle on a split edge is split with it (so no T-junctions): +2
    triangles for an interior edge, +1 on a boundary. The globally longest edge is the
    longest edge of each of its triangles, so each step is a longest-edge bisection (Rivara),
    which keeps the smallest angle above half of what it was."""
    import heapq
    positions = list(positions)
    triangles = [tuple(t) for t in triangles]
    edges = {}  # (min, max) -> set of triangle indices

    def key(a, b):
        return (a, b) if a < b else (b, a)

    def length2(a, b):
        pa, pb = positions[a], positions[b]
        return sum((pa[k] - pb[k]) ** 2 for k in range(3))

    def link(t):
        a, b, c = triangles[t]
        for e in (key(a, b), key(b, c), key(c, a)):
            edges.setdefault(e, set()).add(t)

    def unlink(t):
        a, b, c = triangles[t]
        for e in (key(a, b), key(b, c), key(c, a)):
            users = edges[e]
            users.discard(t)
            if not users:
                del edges[e]

    for t in range(len(triangles)):
        link(t)
    heap = [(-length2(*e), e) for e in edges]
    heapq.heapify(heap)
    deferred = []  # edges too costly for the triangles still to add (checked again below)
    count = len(triangles)
    while count < target:
        if not heap:
            # Only edges with more triangles than remain to add: look for one that fits.
            fitting = [(l, e) for l, e in deferred if e in edges and len(edges[e]) <= target - count]
            if not fitting:
                sys.exit("cannot reach exactly %d triangles by edge splits (at %d; a closed mesh "
                         "only grows by 2)" % (target, count))
            heap = fitting
            heapq.heapify(heap)
            deferred = []
            continue
        negative_length, e = heapq.heappop(heap)
        users = edges.get(e)
        if users is None:
            continue  # split already
        if len(users) > target - count:
            deferred.append((negative_length, e))
            continue
        a, b = e
        m = len(positions)
        pa, pb = positions[a], positions[b]
        positions.append(tuple((pa[k] + pb[k]) / 2 for k in range(3)))
        opposite = []
        for t in sorted(users):
            x, y, z = triangles[t]
            # Rotate so that the split edge is (x, y) in the triangle's own order, which
            # keeps the winding of both halves.
            while key(x, y) != e:
                x, y, z = y, z, x
            unlink(t)
            triangles[t] = (x, m, z)
            link(t)
            triangles.append((m, y, z))
            link(len(triangles) - 1)
            opposite.append(z)
            count += 1
        for n in [key(a, m), key(m, b)] + [key(m, z) for z in opposite]:
            heapq.heappush(heap, (-length2(*n), n))
    return positions, triangles


def refine_to(positions, triangles, target):
    if target < len(triangles):
        sys.exit("--triangles %d is below the mesh's %d triangles" % (target, len(triangles)))
    while 4 * len(triangles) <= target:
        positions, triangles = subdivide_1to4(positions, triangles)
    return bisect_longest(positions, triangles, target)


def read_js(text):
    def array(name):
        match = re.search(r"exports\." + name + r"\s*=\s*(\[.*?\]\])", text, re.S)
        if not match:
            sys.exit("no exports.%s array in the module" % name)
        return json.loads(match.group(1))
    return [tuple(p) for p in array("positions")], [tuple(c) for c in array("cells")]


def write_glb(path, positions, triangles):
    count = len(positions)
    for t in triangles:
        if max(t) >= count or min(t) < 0:
            sys.exit("index out of range in the input mesh")
    pos = struct.pack("<%df" % (3 * count), *[c for p in positions for c in p])
    idx = struct.pack("<%dI" % (3 * len(triangles)), *[i for t in triangles for i in t])
    lo = [min(p[k] for p in positions) for k in range(3)]
    hi = [max(p[k] for p in positions) for k in range(3)]
    doc = {
        "asset": {"version": "2.0", "generator": "gbshade tools/mesh2glb.py"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": len(pos) + len(idx)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(pos), "target": 34962},
                        {"buffer": 0, "byteOffset": len(pos), "byteLength": len(idx), "target": 34963}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": count, "type": "VEC3", "min": lo, "max": hi},
                      {"bufferView": 1, "componentType": 5125, "count": 3 * len(triangles), "type": "SCALAR"}],
    }
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    binary = pos + idx
    binary += b"\0" * (-len(binary) % 4)
    total = 12 + 8 + len(js) + 8 + len(binary)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(b"glTF" + struct.pack("<II", 2, total))
        f.write(struct.pack("<I", len(js)) + b"JSON" + js)
        f.write(struct.pack("<I", len(binary)) + b"BIN\0" + binary)
    import os
    os.replace(tmp, path)
    print("%s: %d vertices, %d triangles" % (path, count, len(triangles)))


# The turn about +Y that takes each front onto +Z: (x, y, z) -> the new (x, y, z). Each
# is a rotation (determinant +1): x -> +Z is a quarter turn, (x, z) -> (-z, x); -z -> +Z a
# half turn, (x, z) -> (-x, -z).
FRONTS = {
    "z": lambda p: (p[0], p[1], p[2]),
    "-z": lambda p: (-p[0], p[1], -p[2]),
    "x": lambda p: (-p[2], p[1], p[0]),
    "-x": lambda p: (p[2], p[1], -p[0]),
}


def first_token(raw):
    """The first word outside `#` comments (an OFF file may open with comments)."""
    for line in raw[:4096].splitlines():
        words = line.split(b"#", 1)[0].split()
        if words:
            return words[0]
    return b""


def main():
    args = sys.argv[1:]
    wanted, front = None, "z"
    while args[:1] in (["--triangles"], ["--front"]) and len(args) >= 2:
        if args[0] == "--front":
            if args[1] not in FRONTS:
                sys.exit("--front: %r is not one of %s" % (args[1], ", ".join(FRONTS)))
            front = args[1]
        else:
            try:
                wanted = int(args[1])
            except ValueError:
                sys.exit("--triangles: %r is not a whole number" % args[1])
        args = args[2:]
    if len(args) != 2:
        sys.exit(__doc__)
    source, target = args
    try:
        raw = open(source, "rb").read()
    except OSError as e:
        sys.exit("cannot read %s: %s" % (source, e.strerror))
    if source.endswith(".gz"):
        raw = gzip.decompress(raw)
    if raw.startswith(b"ply"):
        positions, triangles = read_ply(raw)
    elif first_token(raw).endswith(b"OFF"):
        positions, triangles = read_off(raw.decode("utf-8", errors="replace"))
    else:
        positions, triangles = read_js(raw.decode("utf-8"))
    turn = FRONTS[front]
    positions = [turn(p) for p in positions]
    if wanted is not None:
        positions, triangles = refine_to(positions, triangles, wanted)
    write_glb(target, positions, triangles)


if __name__ == "__main__":
    main()
