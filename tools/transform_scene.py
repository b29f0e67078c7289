#!/usr/bin/env python3
"""Place a glTF scene under one new root node with a similarity transform.

Usage (from the repository root):

    python3 tools/transform_scene.py IN.gltf|IN.glb OUT.gltf [--scale S]
        [--rotate AX,AY,AZ,DEGREES] [--translate X,Y,Z]

The output is a .gltf whose every buffer is embedded (a .glb's BIN chunk and
external .bin files become data URIs), whose scene has one root node carrying
the matrix  T * R * S  (scale first, then the rotation about the axis, then the
translation) and whose old roots are that node's children.  Vertex data,
materials and cameras are untouched, so the loader's node-matrix path does
the whole transform in double precision.  Irradiance from a Lambertian light
is invariant under a similarity (it depends on solid angles only), so every
render method must give the same image: tests/scale_invariance.sh checks it.

Only the Python 3 standard library is used.
"""

import argparse
import base64
import json
import math
import struct
import sys
from pathlib import Path


def read_document(path):
    """The glTF JSON of `path` with every buffer embedded as a data URI."""
    data = path.read_bytes()
    bin_chunk = None
    if data[:4] == b"glTF":
        _, _, total = struct.unpack_from("<4sII", data, 0)
        offset, doc = 12, None
        while offset < total:
            length, kind = struct.unpack_from("<I4s", data, offset)
            chunk = data[offset + 8:offset + 8 + length]
            if kind == b"JSON":
                doc = json.loads(chunk.decode("utf-8"))
            elif kind == b"BIN\0":
                bin_chunk = chunk
            offset += 8 + length
        if doc is None:
            sys.exit(f"{path}: a .glb without a JSON chunk")
    else:
        doc = json.loads(data.decode("utf-8"))
    for i, buf in enumerate(doc.get("buffers", [])):
        uri = buf.get("uri")
        if uri is None:
            if bin_chunk is None:
                sys.exit(f"{path}: buffer {i} has no uri and there is no BIN chunk")
            blob = bin_chunk[:buf["byteLength"]]
        elif uri.startswith("data:"):
            continue
        else:
            blob = (path.parent / uri).read_bytes()
        buf["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode("ascii")
    return doc


def similarity(scale, axis_angle, translate):
    """Column-major 4x4 matrix T * R * S as glTF stores it."""
    ax, ay, az, degrees = axis_angle
    n = math.sqrt(ax * ax + ay * ay + az * az)
    if n == 0:
        sys.exit("--rotate: the axis is zero")
    x, y, z = ax / n, ay / n, az / n
    a = math.radians(degrees)
    c, s, t = math.cos(a), math.sin(a), 1 - math.cos(a)
    r = [[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
         [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
         [t * x * z - s * y, t * y * z + s * x, t * z * z + c]]
    rows = [[r[i][j] * scale for j in range(3)] + [translate[i]] for i in range(3)]
    rows.append([0.0, 0.0, 0.0, 1.0])
    return [rows[i][j] for j in range(4) for i in range(4)]


def numbers(text, count, name):
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        sys.exit(f"{name}: expected {count} comma-separated numbers, got '{text}'")
    if len(values) != count or not all(math.isfinite(v) for v in values):
        sys.exit(f"{name}: expected {count} finite comma-separated numbers, got '{text}'")
    return values


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("input", type=Path)
    ap.add_argument("output", type=Path)
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--rotate", default="0,0,1,0", help="AX,AY,AZ,DEGREES (default none)")
    ap.add_argument("--translate", default="0,0,0", help="X,Y,Z (default none)")
    args = ap.parse_args(argv)
    if not (math.isfinite(args.scale) and args.scale > 0):
        sys.exit("--scale must be a positive finite number")
    doc = read_document(args.input)
    matrix = similarity(args.scale, numbers(args.rotate, 4, "--rotate"),
                        numbers(args.translate, 3, "--translate"))
    scene_index = doc.get("scene", 0)
    scene = doc["scenes"][scene_index]
    nodes = doc.setdefault("nodes", [])
    nodes.append({"name": "transform_scene", "matrix": matrix, "children": list(scene.get("nodes", []))})
    scene["nodes"] = [len(nodes) - 1]
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(doc) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
