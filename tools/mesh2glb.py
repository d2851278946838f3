#!/usr/bin/env python3
"""Converts a triangle mesh to a GLB that gbshade loads (POSITION and u32 indices; gbshade
computes area-weighted normals). Standard library only.

Reads: ASCII or binary little-endian PLY (vertex x, y, z; face vertex_indices lists,
fan-triangulated), optionally gzipped; and the JavaScript modules of the npm mesh packages
(`exports.positions = [...]; exports.cells = [...]`, e.g. the package `bunny`).

Usage: tools/mesh2glb.py INPUT OUTPUT.glb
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


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    source, target = sys.argv[1], sys.argv[2]
    raw = open(source, "rb").read()
    if source.endswith(".gz"):
        raw = gzip.decompress(raw)
    if raw.startswith(b"ply"):
        positions, triangles = read_ply(raw)
    else:
        positions, triangles = read_js(raw.decode("utf-8"))
    write_glb(target, positions, triangles)


if __name__ == "__main__":
    main()
