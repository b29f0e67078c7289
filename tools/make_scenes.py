#!/usr/bin/env python3
"""(Re)generate Penumbra's glTF 2.0 test scenes and check them.

Usage (from the repository root):

    python3 tools/make_scenes.py              # writes ./scenes/ and checks it
    python3 tools/make_scenes.py --out DIR    # writes DIR/ instead
    python3 tools/make_scenes.py --check-only # only re-checks existing files

Only the Python 3 standard library is used, and the output is deterministic:
running the script twice gives the same bytes.

Conventions (what the renderer's tinygltf-based loader expects):

* Metres, Y up.  Every primitive is mode 4 (TRIANGLES) with a float32 VEC3
  POSITION accessor that has min/max, and UNSIGNED_INT or UNSIGNED_SHORT
  indices (one primitive is deliberately non-indexed).  No normals: the
  renderer computes flat normals from the winding.
* Winding is counter-clockwise seen from the side the face's normal points to.
  Faces are one-sided: closed solids (occluders) have outward normals, the
  walls of a room point into the room, floors point up, lights point to the
  side they light.  Every face is built with face(points, normal), which
  orders the polygon's vertices to match the desired normal, and the checker
  at the bottom of this file verifies the orientation again from the file.
* Vertices are split per face (each quad has its own four vertices), as
  exporters do; the renderer welds them.
* Diffuse reflectance is pbrMetallicRoughness.baseColorFactor (metallic 0,
  roughness 1).  A light is a material whose emissiveFactor is normalised to
  a maximum component of 1 and whose KHR_materials_emissive_strength gives
  the scale, so radiance = emissiveFactor * emissiveStrength.
* The camera looks down its local -Z; it is placed by a node translation and
  a rotation quaternion [x, y, z, w].  Scenes under hard/ have no camera.
"""

import argparse
import base64
import json
import math
import struct
import sys
from pathlib import Path

GENERATOR = "penumbra tools/make_scenes.py"
EMISSIVE_EXT = "KHR_materials_emissive_strength"

# glTF enums
BYTE_SIZE = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
FLOAT, USHORT, UINT = 5126, 5123, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
TRIANGLES = 4
NUM_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}

# Reflectances
CORNELL_WHITE = (0.725, 0.71, 0.68)
CORNELL_RED = (0.63, 0.065, 0.05)
CORNELL_GREEN = (0.14, 0.45, 0.091)
WHITE = (0.8, 0.8, 0.8)
GREY = (0.5, 0.5, 0.5)

UP = (0.0, 1.0, 0.0)
DOWN = (0.0, -1.0, 0.0)

# Common perspective set-up for the non-Cornell scenes.
YFOV = math.radians(50.0)
ASPECT = 4.0 / 3.0
ZNEAR = 0.01


# ---------------------------------------------------------------------------
# Small vector / quaternion helpers
# ---------------------------------------------------------------------------

def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0])


def length(a):
    return math.sqrt(dot(a, a))


def normalize(a):
    n = length(a)
    return (a[0] / n, a[1] / n, a[2] / n)


def mean(points):
    n = len(points)
    return (sum(p[0] for p in points) / n,
            sum(p[1] for p in points) / n,
            sum(p[2] for p in points) / n)


def newell_normal(points):
    """Area-weighted normal of a polygon (twice its vector area)."""
    nx = ny = nz = 0.0
    for i, p in enumerate(points):
        q = points[(i + 1) % len(points)]
        nx += (p[1] - q[1]) * (p[2] + q[2])
        ny += (p[2] - q[2]) * (p[0] + q[0])
        nz += (p[0] - q[0]) * (p[1] + q[1])
    return (nx, ny, nz)


def quat_axis_angle(axis, degrees):
    """Unit quaternion [x, y, z, w] rotating by `degrees` about `axis`."""
    ax = normalize(axis)
    h = math.radians(degrees) / 2.0
    s = math.sin(h)
    return [ax[0] * s, ax[1] * s, ax[2] * s, math.cos(h)]


def quat_mul(a, b):
    """Hamilton product a*b (apply b first, then a)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz]


def quat_from_basis(x, y, z):
    """Quaternion of the rotation whose matrix has columns x, y, z."""
    m00, m10, m20 = x
    m01, m11, m21 = y
    m02, m12, m22 = z
    tr = m00 + m11 + m22
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        q = [(m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s]
    elif m00 > m11 and m00 > m22:
        s = math.sqrt(1.0 + m00 - m11 - m22) * 2.0
        q = [0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s]
    elif m11 > m22:
        s = math.sqrt(1.0 + m11 - m00 - m22) * 2.0
        q = [(m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s]
    else:
        s = math.sqrt(1.0 + m22 - m00 - m11) * 2.0
        q = [(m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s]
    if q[3] < 0.0:
        q = [-c for c in q]
    return q


def look_at(eye, target, up=UP):
    """Rotation quaternion for a camera at `eye` looking at `target`
    (the camera looks down its local -Z, local +Y is as close to `up` as
    possible)."""
    z = normalize(sub(eye, target))          # camera +Z points backwards
    x = normalize(cross(up, z))
    y = cross(z, x)
    return quat_from_basis(x, y, z)


def f32(x):
    """Round a double to the nearest float32."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def f32_json(x):
    """Shortest decimal that reads back as the same float32 as `x` (used for
    accessor min/max, so they match the stored data exactly)."""
    x = f32(x)
    for digits in range(6, 10):
        v = float("%.*g" % (digits, x))
        if f32(v) == x:
            return v
    return x


# ---------------------------------------------------------------------------
# Geometry helpers: every face is an oriented planar convex polygon
# ---------------------------------------------------------------------------

def face(points, normal):
    """Return the planar convex polygon `points` ordered counter-clockwise
    seen from the side `normal` points to (so the right-hand-rule normal of
    the result agrees with `normal`)."""
    pts = [tuple(float(c) for c in p) for p in points]
    assert len(pts) >= 3
    n = newell_normal(pts)
    assert length(n) > 0.0, "degenerate face %r" % (pts,)
    nu = normalize(n)
    extent = max(length(sub(p, pts[0])) for p in pts)
    for p in pts:
        assert abs(dot(nu, sub(p, pts[0]))) <= 1e-9 * (1.0 + extent), \
            "non-planar face %r" % (pts,)
    d = dot(nu, normalize(normal))
    assert abs(d) > 1e-6, "desired normal lies in the plane of face %r" % (pts,)
    if d < 0.0:
        pts.reverse()
    # Fan triangulation from vertex 0 must give consistently wound triangles
    # (i.e. the polygon is convex, or at least star-shaped from vertex 0).
    for i in range(1, len(pts) - 1):
        c = cross(sub(pts[i], pts[0]), sub(pts[i + 1], pts[0]))
        assert dot(c, normal) > 0.0, "face not convex: %r" % (pts,)
    return pts


def quad(p0, p1, p2, p3, normal):
    return face([p0, p1, p2, p3], normal)


def rect_y(x0, x1, z0, z1, y, normal):
    """Horizontal rectangle [x0,x1] x [z0,z1] at height y (normal UP/DOWN)."""
    return quad((x0, y, z0), (x1, y, z0), (x1, y, z1), (x0, y, z1), normal)


def rect_x(x, y0, y1, z0, z1, normal):
    """Rectangle in the plane X = x."""
    return quad((x, y0, z0), (x, y1, z0), (x, y1, z1), (x, y0, z1), normal)


def rect_z(z, x0, x1, y0, y1, normal):
    """Rectangle in the plane Z = z."""
    return quad((x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z), normal)


def convex_solid(polygons):
    """Orient the faces of a closed convex polyhedron outwards."""
    verts = sorted({tuple(p) for poly in polygons for p in poly})
    centre = mean(verts)
    return [face(poly, sub(mean(poly), centre)) for poly in polygons]


def box(x0, x1, y0, y1, z0, z1):
    """Closed axis-aligned box, 6 quads, outward normals."""
    return convex_solid([
        rect_y(x0, x1, z0, z1, y0, DOWN), rect_y(x0, x1, z0, z1, y1, UP),
        rect_x(x0, y0, y1, z0, z1, (-1, 0, 0)), rect_x(x1, y0, y1, z0, z1, (1, 0, 0)),
        rect_z(z0, x0, x1, y0, y1, (0, 0, -1)), rect_z(z1, x0, x1, y0, y1, (0, 0, 1)),
    ])


def centred_box(sx, sy, sz):
    """Closed box of size sx x sy x sz centred on the origin (for nodes with
    TRS transforms)."""
    return box(-sx / 2, sx / 2, -sy / 2, sy / 2, -sz / 2, sz / 2)


def extrusion(bottom, top):
    """Closed convex solid between two translated copies of a convex polygon
    (corresponding corners): both caps and one quad per side, outward normals."""
    sides = []
    n = len(bottom)
    for i in range(n):
        j = (i + 1) % n
        sides.append([bottom[i], bottom[j], top[j], top[i]])
    return convex_solid([bottom, top] + sides)


def prism(base_xz, y0, y1):
    """Closed vertical prism over the convex polygon `base_xz` [(x, z), ...]
    from y0 to y1: bottom, top and one quad per side, outward normals."""
    return extrusion([(x, y0, z) for x, z in base_xz], [(x, y1, z) for x, z in base_xz])


def tetrahedron(a, b, c, d):
    """Closed tetrahedron, 4 triangles, outward normals."""
    return convex_solid([[a, b, c], [a, b, d], [a, c, d], [b, c, d]])


def floor_quad(half, y=0.0):
    """Square floor [-half, half]^2 at height y facing up."""
    return [rect_y(-half, half, -half, half, y, UP)]


def ceiling_light(cx, cz, wx, wz, y):
    """Rectangular light wx x wz centred on (cx, y, cz), facing down."""
    return [rect_y(cx - wx / 2, cx + wx / 2, cz - wz / 2, cz + wz / 2, y, DOWN)]


def count_triangles(faces):
    return sum(len(f) - 2 for f in faces)


# ---------------------------------------------------------------------------
# Scene container and glTF writers
# ---------------------------------------------------------------------------

class Scene:
    """Collects materials, meshes, nodes and a camera, then serialises them
    into a glTF JSON document plus one binary buffer."""

    def __init__(self, name):
        self.name = name
        self.materials = []
        self._material_index = {}
        self.meshes = []
        self.nodes = []
        self.roots = []
        self.cameras = []
        self.faces = 0
        self.triangles = 0

    # -- materials ---------------------------------------------------------
    def material(self, name, color):
        """Diffuse material with reflectance `color`."""
        if name not in self._material_index:
            self._material_index[name] = len(self.materials)
            self.materials.append({
                "name": name,
                "pbrMetallicRoughness": {
                    "baseColorFactor": [float(c) for c in color] + [1.0],
                    "metallicFactor": 0.0,
                    "roughnessFactor": 1.0,
                },
            })
        return self._material_index[name]

    def light_material(self, name, radiance):
        """Emissive (black) material with the given radiance (r, g, b)."""
        assert name not in self._material_index
        strength = float(max(radiance))
        assert strength > 0.0
        self._material_index[name] = len(self.materials)
        self.materials.append({
            "name": name,
            "pbrMetallicRoughness": {
                "baseColorFactor": [0.0, 0.0, 0.0, 1.0],
                "metallicFactor": 0.0,
                "roughnessFactor": 1.0,
            },
            "emissiveFactor": [c / strength for c in radiance],
            "extensions": {EMISSIVE_EXT: {"emissiveStrength": strength}},
        })
        return self._material_index[name]

    # -- meshes and nodes --------------------------------------------------
    def mesh(self, name, faces, material, indexed=True, index_type=UINT):
        self.meshes.append({"name": name, "faces": faces, "material": material,
                            "indexed": indexed, "index_type": index_type})
        self.faces += len(faces)
        self.triangles += count_triangles(faces)
        return len(self.meshes) - 1

    def node(self, name, mesh=None, camera=None, translation=None,
             rotation=None, scale=None, matrix=None, children=None, root=True):
        n = {"name": name}
        if mesh is not None:
            n["mesh"] = mesh
        if camera is not None:
            n["camera"] = camera
        if matrix is not None:
            assert translation is None and rotation is None and scale is None
            n["matrix"] = [float(v) for v in matrix]
        if translation is not None:
            n["translation"] = [float(v) for v in translation]
        if rotation is not None:
            n["rotation"] = [float(v) for v in rotation]
        if scale is not None:
            n["scale"] = [float(v) for v in scale]
        if children:
            n["children"] = list(children)
        self.nodes.append(n)
        index = len(self.nodes) - 1
        if root:
            self.roots.append(index)
        return index

    def obj(self, name, faces, material, indexed=True, index_type=UINT,
            root=True, **transform):
        """One object = its own mesh + its own node."""
        m = self.mesh(name, faces, material, indexed, index_type)
        return self.node(name, mesh=m, root=root, **transform)

    def camera(self, eye, target=None, rotation=None, yfov=YFOV,
               aspect=ASPECT, znear=ZNEAR):
        self.cameras.append({
            "name": "camera",
            "type": "perspective",
            "perspective": {"yfov": yfov, "aspectRatio": aspect, "znear": znear},
        })
        if rotation is None:
            rotation = look_at(eye, target)
        return self.node("camera", camera=len(self.cameras) - 1,
                         translation=eye, rotation=rotation)

    # -- serialisation -----------------------------------------------------
    def build(self):
        """Return (glTF JSON dict without buffers[].uri, binary buffer)."""
        blob = bytearray()
        views, accessors, meshes = [], [], []

        def add_view(data, target):
            while len(blob) % 4:
                blob.append(0)
            views.append({"buffer": 0, "byteOffset": len(blob),
                          "byteLength": len(data), "target": target})
            blob.extend(data)
            return len(views) - 1

        for m in self.meshes:
            positions, indices = [], []
            for f in m["faces"]:
                if m["indexed"]:
                    base = len(positions)
                    positions.extend(f)
                    for i in range(1, len(f) - 1):
                        indices.extend((base, base + i, base + i + 1))
                else:
                    for i in range(1, len(f) - 1):
                        positions.extend((f[0], f[i], f[i + 1]))
            flat = [c for p in positions for c in p]
            pview = add_view(struct.pack("<%df" % len(flat), *flat), ARRAY_BUFFER)
            lo = [f32_json(min(f32(p[k]) for p in positions)) for k in range(3)]
            hi = [f32_json(max(f32(p[k]) for p in positions)) for k in range(3)]
            accessors.append({"bufferView": pview, "byteOffset": 0,
                              "componentType": FLOAT, "count": len(positions),
                              "type": "VEC3", "min": lo, "max": hi})
            prim = {"attributes": {"POSITION": len(accessors) - 1},
                    "material": m["material"], "mode": TRIANGLES}
            if m["indexed"]:
                itype = m["index_type"]
                assert itype in (USHORT, UINT)
                assert itype == UINT or len(positions) <= 65535
                fmt = "<%d%s" % (len(indices), "H" if itype == USHORT else "I")
                iview = add_view(struct.pack(fmt, *indices), ELEMENT_ARRAY_BUFFER)
                accessors.append({"bufferView": iview, "byteOffset": 0,
                                  "componentType": itype, "count": len(indices),
                                  "type": "SCALAR",
                                  "min": [min(indices)], "max": [max(indices)]})
                prim["indices"] = len(accessors) - 1
            meshes.append({"name": m["name"], "primitives": [prim]})

        doc = {"asset": {"version": "2.0", "generator": GENERATOR}}
        if any(EMISSIVE_EXT in mat.get("extensions", {}) for mat in self.materials):
            doc["extensionsUsed"] = [EMISSIVE_EXT]
        doc["scene"] = 0
        doc["scenes"] = [{"name": self.name, "nodes": list(self.roots)}]
        doc["nodes"] = self.nodes
        if self.cameras:
            doc["cameras"] = self.cameras
        doc["meshes"] = meshes
        doc["materials"] = self.materials
        doc["accessors"] = accessors
        doc["bufferViews"] = views
        doc["buffers"] = [{"byteLength": len(blob)}]
        return doc, bytes(blob)


def write_gltf(scene, path, external_bin=False):
    """Write `scene` as .gltf, the buffer embedded as a base64 data URI or,
    with external_bin, as a .bin file next to it.  Returns the files written."""
    doc, blob = scene.build()
    written = [path]
    if external_bin:
        bin_path = path.with_suffix(".bin")
        doc["buffers"][0] = {"uri": bin_path.name, "byteLength": len(blob)}
        bin_path.write_bytes(blob)
        written.append(bin_path)
    else:
        doc["buffers"][0] = {
            "uri": "data:application/octet-stream;base64,"
                   + base64.b64encode(blob).decode("ascii"),
            "byteLength": len(blob)}
    path.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return written


def write_glb(scene, path):
    """Write `scene` as binary glTF: 12-byte header, JSON chunk padded with
    spaces to 4 bytes, BIN chunk padded with zeros."""
    doc, blob = scene.build()
    json_bytes = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    json_bytes += b" " * (-len(json_bytes) % 4)
    bin_bytes = blob + b"\0" * (-len(blob) % 4)
    total = 12 + 8 + len(json_bytes) + 8 + len(bin_bytes)
    out = struct.pack("<4sII", b"glTF", 2, total)
    out += struct.pack("<I4s", len(json_bytes), b"JSON") + json_bytes
    out += struct.pack("<I4s", len(bin_bytes), b"BIN\0") + bin_bytes
    path.write_bytes(out)
    return [path]


def matrix_column_major(rows):
    """Flatten a row-major 4x4 matrix into glTF's column-major 16 numbers."""
    return [rows[r][c] for c in range(4) for r in range(4)]


# ---------------------------------------------------------------------------
# Scenes.  The first line of each docstring is the scene's README line.
# ---------------------------------------------------------------------------

def scene_cornell():
    """The Cornell box (Cornell University Program of Computer Graphics data, mm scaled to metres): red/green walls, two white blocks resting on the floor, open front; the reference scene.

    The room is an exact axis-aligned box x in [0, 0.556], y in [0, 0.5488],
    z in [0, 0.5592].  NOTE: the published room walls are slightly skewed and
    non-planar; they were snapped to this exact box.  Room faces point into
    the room, there is no front wall (z = 0 is open).  The light is the
    published light quad, placed 0.1 mm below the ceiling (y = 0.5487) so
    that it does not coincide with the ceiling, facing down, radiance
    (17, 12, 4).  The blocks are closed convex polyhedra including their
    bottom quads, which rest on the floor (contacts).  Tests: colour bleeding,
    contact shadows, the published camera.
    """
    s = Scene("cornell")
    mm = 0.001
    X, Y, Z = 556 * mm, 548.8 * mm, 559.2 * mm
    white = s.material("cornell_white", CORNELL_WHITE)
    red = s.material("cornell_red", CORNELL_RED)
    green = s.material("cornell_green", CORNELL_GREEN)

    s.obj("floor", [rect_y(0, X, 0, Z, 0.0, UP)], white)
    s.obj("ceiling", [rect_y(0, X, 0, Z, Y, DOWN)], white)
    s.obj("back_wall", [rect_z(Z, 0, X, 0, Y, (0, 0, -1))], white)
    s.obj("left_wall", [rect_x(X, 0, Y, 0, Z, (-1, 0, 0))], red)     # x = 0.556
    s.obj("right_wall", [rect_x(0.0, 0, Y, 0, Z, (1, 0, 0))], green)  # x = 0

    light = s.light_material("cornell_light", (17.0, 12.0, 4.0))
    # 0.1 mm below the ceiling (548.7 mm instead of 548.8 mm).
    s.obj("light", [rect_y(213 * mm, 343 * mm, 227 * mm, 332 * mm, 548.7 * mm, DOWN)],
          light)

    short_xz = [(130, 65), (82, 225), (240, 272), (290, 114)]
    tall_xz = [(423, 247), (265, 296), (314, 456), (472, 406)]
    s.obj("short_block", prism([(x * mm, z * mm) for x, z in short_xz], 0.0, 165 * mm),
          white)
    s.obj("tall_block", prism([(x * mm, z * mm) for x, z in tall_xz], 0.0, 330 * mm),
          white)

    # Published camera: 35 mm lens, 25 mm x 25 mm film, looking along +Z.
    s.camera(eye=(278 * mm, 273 * mm, -800 * mm), rotation=[0.0, 1.0, 0.0, 0.0],
             yfov=2.0 * math.atan(0.0125 / 0.035), aspect=1.0)
    return s


def scene_single_occluder():
    """A 0.6 x 0.02 x 0.6 m plate at height 0.8 m between a 0.5 m square light (y = 2, radiance 10) and a 4 x 4 m floor: the simplest umbra/penumbra case.

    The plate is a thin closed box centred on the origin in its mesh and
    placed by a node translation.  Tests: basic penumbra, node translation.
    """
    s = Scene("single_occluder")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(2.0), white)
    s.obj("plate", centred_box(0.6, 0.02, 0.6), white, translation=(0.0, 0.8, 0.0))
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 0.5, 0.5, 2.0), light)
    s.camera(eye=(0.0, 1.7, 3.4), target=(0.0, 0.2, 0.0))
    return s


def scene_skew_bars():
    """Six thin bars (1.6 x 0.04 x 0.04 m) at heights 0.6..1.6 m under a 0.8 m square light, each yawed and slightly tilted so no two bars have parallel edges: rich in EEE (edge-edge-edge) events.

    The bars are children of a parent node rotated 10 degrees about Y; each
    bar node has a TRS rotation (yaw about Y, pitch about Z which lifts one
    end, roll about X, the bar's long axis) and a translation.  Tests: node
    hierarchy, TRS rotations, skew-edge visibility events.
    """
    s = Scene("skew_bars")
    white = s.material("white", WHITE)
    grey = s.material("grey", GREY)
    s.obj("floor", floor_quad(2.0), white)
    light = s.light_material("light", (12.0, 12.0, 12.0))
    s.obj("light", ceiling_light(0.0, 0.0, 0.8, 0.8, 2.5), light)

    yaws = [0.0, 30.0, 60.0, 95.0, 125.0, 160.0]
    pitches = [3.0, -2.0, 4.0, -3.5, 2.5, -4.0]   # about Z: lifts one end
    rolls = [4.0, -3.0, 2.0, 5.0, -5.0, 3.0]      # about X: the bar's long axis
    heights = [0.6, 0.8, 1.0, 1.2, 1.4, 1.6]
    children = []
    for i, (yaw, pitch, roll, h) in enumerate(zip(yaws, pitches, rolls, heights)):
        q = quat_mul(quat_axis_angle(UP, yaw),
                     quat_mul(quat_axis_angle((0, 0, 1), pitch),
                              quat_axis_angle((1, 0, 0), roll)))
        # Each bar is its own mesh (one object = one mesh + one node).
        bar_mesh = s.mesh("bar%d" % i, centred_box(1.6, 0.04, 0.04), grey)
        children.append(s.node("bar%d" % i, mesh=bar_mesh, translation=(0.0, h, 0.0),
                               rotation=q, root=False))
    s.node("bars", rotation=quat_axis_angle(UP, 10.0), children=children)
    s.camera(eye=(2.4, 1.9, 2.9), target=(0.0, 0.7, 0.0))
    return s


def scene_boxes_on_floor():
    """Binary .glb: five boxes of different sizes resting exactly on a 3 x 3 m floor (two touching face to face) under a 1.0 x 0.4 m light: contact shadows and box-box contact.

    Two boxes are in world coordinates and share the plane x = -0.5 (the
    smaller face lies inside the larger one); one box is a unit cube with a
    node TRS (non-uniform scale + Y rotation); one is a child of a translated
    parent node with its own Y rotation.  All coordinates that decide a
    contact are dyadic (exact in float32 and under the node transforms).
    Indices are UNSIGNED_SHORT.  Tests: GLB loading, 16-bit indices, scale,
    hierarchy, contacts.
    """
    s = Scene("boxes_on_floor")
    white = s.material("white", WHITE)
    grey = s.material("grey", GREY)
    us = {"index_type": USHORT}
    s.obj("floor", floor_quad(1.5), white, **us)
    s.obj("box_a", box(-1.0, -0.5, 0.0, 0.5, -0.75, -0.25), grey, **us)
    s.obj("box_b", box(-0.5, -0.125, 0.0, 0.25, -0.625, -0.375), grey, **us)  # touches box_a
    s.obj("box_c", centred_box(1.0, 1.0, 1.0), grey, translation=(0.625, 0.375, -0.375),
          rotation=quat_axis_angle(UP, 30.0), scale=(0.25, 0.75, 0.375), **us)
    child = s.obj("box_d", centred_box(0.375, 0.5, 0.375), grey, root=False,
                  translation=(0.0, 0.25, 0.0), rotation=quat_axis_angle(UP, 45.0), **us)
    s.node("box_d_group", translation=(0.5, 0.0, 0.5), children=[child])
    s.obj("box_e", box(-0.25, 0.0, 0.0, 1.0, 0.5, 0.75), grey, **us)
    light = s.light_material("light", (8.0, 8.0, 8.0))
    s.obj("light", ceiling_light(0.0, 0.0, 1.0, 0.4, 2.0), light, **us)
    s.camera(eye=(2.0, 1.7, 2.6), target=(0.0, 0.25, 0.0))
    return s


def scene_two_lights():
    """External .bin buffer: a 0.5 m cube on a 4 x 4 m floor lit by a warm square light (x = -1, y = 2) and a cool triangular light (x = +1, y = 1.8) tilted 20 degrees toward the centre: two lights, coloured shadows.

    The triangle light is a non-indexed primitive placed by a node `matrix`
    (rotation of -20 degrees about Z, then translation).  Tests: external
    buffers, matrix nodes, non-indexed primitives, triangle lights, several
    lights.
    """
    s = Scene("two_lights")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(2.0), white)
    s.obj("cube", box(-0.25, 0.25, 0.0, 0.5, -0.25, 0.25), white)
    warm = s.light_material("warm_light", (10.0, 8.0, 6.0))
    s.obj("warm_light", ceiling_light(-1.0, 0.0, 0.4, 0.4, 2.0), warm)
    cool = s.light_material("cool_light", (4.0, 6.0, 10.0))
    tri = [face([(-0.25, 0.0, -0.2), (0.25, 0.0, -0.2), (0.0, 0.0, 0.3)], DOWN)]
    a = math.radians(-20.0)           # turns the -Y normal toward -X (the centre)
    c, sn = math.cos(a), math.sin(a)
    rows = [[c, -sn, 0.0, 1.0],
            [sn, c, 0.0, 1.8],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0]]
    s.obj("cool_light", tri, cool, indexed=False, matrix=matrix_column_major(rows))
    s.camera(eye=(0.0, 1.6, 3.6), target=(0.0, 0.3, 0.0))
    return s


def scene_floor_box_bar():
    """A 0.4 m box on a 4 x 4 m floor and a skew bar (1.2 x 0.08 x 0.08 m, yawed 35 degrees, one end lifted) above it under a 0.6 m square light: contact shadows, the bar's penumbra crossing the box and the floor, EEE events; the adaptive-sampling benchmark's direct-light scene.

    The bar is placed by a node TRS (yaw about Y, pitch about Z).  The
    camera looks down on the floor behind the box and the bar; the light is
    out of view.
    """
    s = Scene("floor_box_bar")
    white = s.material("white", WHITE)
    grey = s.material("grey", GREY)
    s.obj("floor", floor_quad(2.0), white)
    s.obj("box", box(-0.45, -0.05, 0.0, 0.4, -0.3, 0.1), grey)
    q = quat_mul(quat_axis_angle(UP, 35.0), quat_axis_angle((0, 0, 1), 4.0))
    s.obj("bar", centred_box(1.2, 0.08, 0.08), grey, translation=(0.15, 0.75, 0.1), rotation=q)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 0.6, 0.6, 2.2), light)
    s.camera(eye=(0.9, 2.3, 1.7), target=(0.0, 0.0, -0.1))
    return s


def scene_edge_in_light_plane():
    """Occluder box beside the light whose top face lies exactly in the light's plane (y = 1.5) and whose top edge z = 0.25 is collinear with a light edge.

    Light: square x, z in [-0.25, 0.25] at y = 1.5 facing down.  Box: x in
    [0.5, 1], y in [1, 1.5], z in [-0.25, 0.25]; it does not overlap the
    light.  All coordinates dyadic.
    """
    s = Scene("edge_in_light_plane")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(2.0), white)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 0.5, 0.5, 1.5), light)
    s.obj("box", box(0.5, 1.0, 1.0, 1.5, -0.25, 0.25), white)
    return s


def scene_vertex_on_ev_plane():
    """Lower occluders with vertices exactly on the critical plane z = 0.25 spanned by the light edge (z = 0.25, y = 2) and the parallel top edge of an upper occluder.

    Light corners (+-0.25, 2, +-0.25).  Occluder A: x in [-0.5, 0.5],
    y in [0.9375, 1], z in [0, 0.25]; its top edge (-0.5..0.5, 1, 0.25) is
    parallel to the light edge z = 0.25, so the EV/EE plane through them is
    z = 0.25.  Occluder B (box, z in [0.25, 0.5625], lower) has a whole face
    in that plane; occluder C (tetrahedron) touches it with a single vertex
    (0.625, 0.5, 0.25).  All coordinates are multiples of 1/64.
    """
    s = Scene("vertex_on_ev_plane")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(2.0), white)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 0.5, 0.5, 2.0), light)
    s.obj("occluder_a", box(-0.5, 0.5, 0.9375, 1.0, 0.0, 0.25), white)
    s.obj("occluder_b", box(-0.375, 0.125, 0.25, 0.5, 0.25, 0.5625), white)
    s.obj("occluder_c", tetrahedron((0.625, 0.5, 0.25), (0.5, 0.25, 0.5),
                                    (0.75, 0.25, 0.5), (0.625, 0.25, 0.375)), white)
    return s


def scene_parallel_edges():
    """Axis-aligned occluder boxes at four heights whose edges are exactly parallel to each other and to the light's edges, several sharing x/z coordinates with the light edges (degenerate D1 case).

    Light: square x, z in [-0.25, 0.25] at y = 2.  All coordinates dyadic;
    the lowest box rests on the floor.
    """
    s = Scene("parallel_edges")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(2.0), white)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 0.5, 0.5, 2.0), light)
    s.obj("box1", box(-0.5, 0.5, 1.25, 1.3125, -0.125, 0.125), white)
    s.obj("box2", box(-0.25, 0.75, 0.875, 0.9375, 0.0, 0.25), white)
    s.obj("box3", box(-0.75, 0.25, 0.5, 0.5625, -0.25, 0.0), white)
    s.obj("box4", box(-0.25, 0.25, 0.0, 0.25, 0.25, 0.5), white)
    return s


def scene_touching_light_plane():
    """Occluder box whose top face is exactly in the light's plane (y = 1.5) and partly under the light, so the occluder touches the light and overlaps its outline.

    Light: x, z in [-0.25, 0.25] at y = 1.5 facing down.  Box: x in
    [0.125, 0.625], y in [1, 1.5], z in [-0.125, 0.375]; the overlap with the
    light is x in [0.125, 0.25], z in [-0.125, 0.25].  All coordinates dyadic.
    """
    s = Scene("touching_light_plane")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(2.0), white)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 0.5, 0.5, 1.5), light)
    s.obj("box", box(0.125, 0.625, 1.0, 1.5, -0.125, 0.375), white)
    return s


def scene_sliver():
    """Sliver occluders: a closed 1.0 x 0.3 m box only 5e-5 m thick standing on edge on the floor, and a thin triangular plate whose top/bottom triangles have a ~0.002 rad angle.

    The sliver box spans x in [-0.5, 0.5], y in [0, 0.3], z in
    [-2.5e-5, 2.5e-5].  The triangle plate is a closed prism (1/64 m thick,
    y in [1, 1.015625]) over the triangle (-0.5, 0.25), (0.5, 0.25),
    (0.5, 0.25 + 1/512).  Light: x, z in [-0.25, 0.25] at y = 2.
    """
    s = Scene("sliver")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(2.0), white)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 0.5, 0.5, 2.0), light)
    s.obj("sliver_box", box(-0.5, 0.5, 0.0, 0.3, -2.5e-5, 2.5e-5), white)
    s.obj("sliver_triangle", prism([(-0.5, 0.25), (0.5, 0.25), (0.5, 0.25 + 1 / 512)],
                                   1.0, 1.0 + 1 / 64), white)
    return s


def scene_offset_1e4():
    """The single_occluder set-up translated by (1e4, 0, 1e4) in the vertex data; all coordinates are multiples of 1/64 so they stay exact in float32 (spacing ~1e-3 at 1e4): plate 38/64 m wide, y in [51/64, 52/64].

    Tests: precision far from the origin.  Floor 4 x 4 m, light 0.5 m square
    at y = 2, plate x, z in [-19/64, 19/64] (0.59375 m instead of 0.6 m) and
    1/64 m thick (instead of 0.02 m) at height ~0.8 m, all offset by 10000 m
    in x and z.
    """
    s = Scene("offset_1e4")
    white = s.material("white", WHITE)
    ox, oz = 10000.0, 10000.0
    s.obj("floor", [rect_y(ox - 2, ox + 2, oz - 2, oz + 2, 0.0, UP)], white)
    h = 19 / 64
    s.obj("plate", box(ox - h, ox + h, 51 / 64, 52 / 64, oz - h, oz + h), white)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(ox, oz, 0.5, 0.5, 2.0), light)
    return s


def scene_receiver_coplanar_with_light():
    """A light quad set into a hole in a large white ceiling (4 quads around the hole, coplanar with the light, facing down) over a floor and one occluder: a receiver coplanar with the light and sharing its edges.

    Ceiling y = 2, x, z in [-2, 2], hole = light = x, z in [-0.25, 0.25].
    The ceiling quads are arranged as a pinwheel around the hole.  The
    occluder is a box x, z in [-0.375, 0.375], y in [1, 1.0625].
    """
    s = Scene("receiver_coplanar_with_light")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(2.0), white)
    y, h, H = 2.0, 0.25, 2.0
    s.obj("ceiling", [rect_y(-H, h, h, H, y, DOWN),      # pinwheel around the hole
                      rect_y(h, H, -h, H, y, DOWN),
                      rect_y(-h, H, -H, -h, y, DOWN),
                      rect_y(-H, -h, -H, h, y, DOWN)], white)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 2 * h, 2 * h, y), light)
    s.obj("occluder", box(-0.375, 0.375, 1.0, 1.0625, -0.375, 0.375), white)
    return s


def scene_t_junctions():
    """T-junctions: the floor is one quad on the left half and two on the right (vertex (0, 0, 0) in the middle of the left quad's edge), and the occluder's bottom face is three triangles with a T-junction on its diagonal.

    Floor: x in [-2, 0] one quad; x in [0, 2] split at z = 0.  Occluder: box
    x, z in [-0.25, 0.25], y in [0.5, 1], floating over the floor's T-junction;
    its bottom face ABCD is split into triangles (A, B, M), (B, C, M) and
    (C, D, A) with M the midpoint of the diagonal AC, an edge of (C, D, A).
    Light: x, z in [-0.25, 0.25] at y = 2.
    """
    s = Scene("t_junctions")
    white = s.material("white", WHITE)
    s.obj("floor", [rect_y(-2.0, 0.0, -2.0, 2.0, 0.0, UP),
                    rect_y(0.0, 2.0, -2.0, 0.0, 0.0, UP),
                    rect_y(0.0, 2.0, 0.0, 2.0, 0.0, UP)], white)
    x0, x1, y0, y1, z0, z1 = -0.25, 0.25, 0.5, 1.0, -0.25, 0.25
    a, b, c, d = (x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)
    m = mean([a, c])
    faces = [f for f in box(x0, x1, y0, y1, z0, z1) if newell_normal(f)[1] >= 0.0]
    faces += [face([a, b, m], DOWN), face([b, c, m], DOWN), face([c, d, a], DOWN)]
    s.obj("occluder", faces, white)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 0.5, 0.5, 2.0), light)
    return s


def scene_tilted_light():
    """A triangular light tilted so that its plane (normal (0, -0.78, 0.62)) cuts the floor at z ~ -1.26: the floor beyond that line (z < -1.26) is dark, the rest sees the light whole or past one box.

    Tests: a receiver crossed by the light's plane (the visible part of the
    light is bounded by the floor's horizon for every floor point, and the
    floor's part behind the plane is unlit).  The light is a triangle in its
    local XZ plane facing -Y, placed by a node matrix (rotation about X by
    -38.48 degrees, then translation to (0, 1, 0)); a 0.3 m box stands on the
    floor under it.
    """
    s = Scene("tilted_light")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(2.0), white)
    s.obj("box", box(-0.15, 0.15, 0.0, 0.3, -0.45, -0.15), white)
    light = s.light_material("light", (8.0, 8.0, 8.0))
    tri = [face([(-0.3, 0.0, -0.25), (0.3, 0.0, -0.25), (0.0, 0.0, 0.3)], DOWN)]
    a = -math.atan2(0.62, 0.78)         # turns the -Y normal to (0, -0.78, 0.62)
    c, sn = math.cos(a), math.sin(a)
    rows = [[1.0, 0.0, 0.0, 0.0],
            [0.0, c, -sn, 1.0],
            [0.0, sn, c, 0.0],
            [0.0, 0.0, 0.0, 1.0]]
    s.obj("light", tri, light, matrix=matrix_column_major(rows))
    return s


def scene_flap_on_light():
    """A triangular flap hanging from one edge of a triangular light (they share the edge exactly) over a floor: an occluder touching the light along a whole edge.

    Light: triangle (-0.375, 2, -0.25), (0.375, 2, -0.25), (0, 2, 0.375)
    facing down.  Flap: triangle on the light edge z = -0.25 down to
    (0, 1.5, 0.125) (under the light), facing away from the light; a second
    flap hangs outward from another light edge as a closed thin tetrahedron
    whose top edge is that light edge.  All coordinates dyadic.
    """
    s = Scene("flap_on_light")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(2.0), white)
    a, b, c = (-0.375, 2.0, -0.25), (0.375, 2.0, -0.25), (0.0, 2.0, 0.375)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", [face([a, b, c], DOWN)], light)
    s.obj("flap", [face([a, b, (0.0, 1.5, 0.125)], (0.0, -0.25, -1.0))], white)
    s.obj("outer_flap", tetrahedron(b, c, (0.5, 1.625, 0.125), (0.375, 1.5, 0.0)), white)
    return s


def scene_shared_edge_boxes():
    """Boxes resting on the floor, two of which share exactly one vertical edge (each box's corner is the other's: a non-manifold edge between two solids), plus one sharing part of a face and one a single corner, lit by two lights.

    Tests: shared-edge and shared-corner contacts between solids (the notch
    beside the shared edge sees the lights only through a wedge).  Box A:
    x, z in [-0.5, 0], y in [0, 0.5]; box B: x, z in [0, 0.375], y in
    [0, 0.5] (shares A's edge x = z = 0); box C: x in [-0.75, -0.5], z in
    [-0.5, -0.25], y in [0, 0.25] (part of a face shared with A); box D:
    x in [0.375, 0.625], z in [-0.25, 0], y in [0.5, 0.75] (its corner on
    B's top corner).  Lights: 0.5 m square at (-0.5, 2, 0.5) and 0.375 m
    square at (0.75, 1.75, -0.75).  All coordinates dyadic.  A's and B's
    shared vertical edges overlap, so a ring edge along them is held by both:
    its label is the lower id (backprojection.cpp, canonical_label; with the
    first edge on the line instead, the traversal gave 4 regions the other
    one).
    """
    s = Scene("shared_edge_boxes")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(2.0), white)
    s.obj("box_a", box(-0.5, 0.0, 0.0, 0.5, -0.5, 0.0), white)
    s.obj("box_b", box(0.0, 0.375, 0.0, 0.5, 0.0, 0.375), white)
    s.obj("box_c", box(-0.75, -0.5, 0.0, 0.25, -0.5, -0.25), white)
    s.obj("box_d", box(0.375, 0.625, 0.5, 0.75, -0.25, 0.0), white)
    warm = s.light_material("warm_light", (10.0, 9.0, 8.0))
    s.obj("warm_light", ceiling_light(-0.5, 0.5, 0.5, 0.5, 2.0), warm)
    cool = s.light_material("cool_light", (6.0, 7.0, 10.0))
    s.obj("cool_light", ceiling_light(0.75, -0.75, 0.375, 0.375, 1.75), cool)
    return s


def crowd_boxes_scene(name, frames):
    """Boxes taken out of a random crowd (renderer/random_crowd.cpp) over the crowd's 6 x 6 m
    floor under its 1.6 m square light at y = 2.6: each frame is (origin, rotation columns x,
    y, z, local box extents (x0, x1, y0, y1, z0, z1)), placed by a node matrix."""
    s = Scene(name)
    white = s.material("white", WHITE)
    s.obj("floor", [rect_y(-3.0, 3.0, -3.0, 3.0, 0.0, UP)], white)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 1.6, 1.6, 2.6), light)
    for i, (origin, ex, ey, ez, extents) in enumerate(frames):
        rows = [[ex[r], ey[r], ez[r], origin[r]] for r in range(3)] + [[0.0, 0.0, 0.0, 1.0]]
        s.obj("box%d" % i, box(*extents), white, matrix=matrix_column_major(rows))
    return s


def scene_face_edge_on_hole():
    """Four rotated boxes of a random crowd whose shadows leave a small hole of light; one box's face turns edge-on across the hole, so the hole's side passes from one of that face's edges to the opposite, parallel one.

    Tests: the D1 plane of two parallel edges of one face (the face's own
    plane), fanned from where another box's edge pierces it: the hole's
    corner on that edge jumps from one edge's line to the other's.  The
    boxes are boxes 13, 22, 29 and 35 of renderer/random_crowd.cpp's crowd
    of 40 (seed 5), each the local box [0, w] x [0, h] x [0, d] placed by
    its frame as a node matrix (rotation columns, origin), over the crowd's
    6 x 6 m floor and 1.6 m square light at y = 2.6.  The face's plane
    holds both edges, and the test that a line of that plane crossing an
    edge does not enter its box sees the face's normal at 90 degrees to the
    line but for rounding.
    """
    frames = [  # origin, rotation columns x, y, z, box extents (x0, x1, y0, y1, z0, z1)
        ((1.2961046695709229, 0.92608232498168952, -0.14559626579284668),
         (-0.67221394414459601, 0.73759620294875794, 0.063876871347464947),
         (0.2647148677188611, 0.32002900450061655, -0.90967437860309663),
         (-0.69141481912535818, -0.59458664437903319, -0.41038064064954299),
         (0, 0.16082701683044434, 0, 0.15891814231872559, 0, 0.42287003993988037)),
        ((0.51610350608825684, 1.3555764198303224, -0.38616347312927246),
         (0.78121900158343904, -0.24420814522786655, -0.5745078357771457),
         (0.30216806325267415, 0.95323766407553268, 0.0056936225682646252),
         (0.54625207836227274, -0.17804588619843814, 0.81847927847484958),
         (0, 0.48379411697387698, 0, 0.23764379024505616, 0, 0.2977857828140259)),
        ((1.2442417144775391, 1.0290569305419923, -0.12481236457824707),
         (-0.8764984434685128, 0.19972885011529196, 0.4380169688823683),
         (-0.06472091982680718, 0.85272282748349337, -0.51833867502370334),
         (-0.47703425572389069, -0.48267190297362411, -0.73448359610393898),
         (0, 0.47700812816619875, 0, 0.20188181400299074, 0, 0.24268486499786379)),
        ((0.79743766784667969, 0.74947271347045907, -0.40798640251159668),
         (-0.38767351668340932, 0.57138821738092849, 0.72334276073004522),
         (0.66079460502096798, -0.37485340589409688, 0.65025795963200517),
         (0.64269723388038746, 0.73006878383330454, -0.23224951331414734),
         (0, 0.37472071647644045, 0, 0.27912027835845948, 0, 0.18733704090118408)),
    ]
    return crowd_boxes_scene("face_edge_on_hole", frames)


def scene_face_edge_on_corner():
    """Four rotated boxes of a random crowd; seen from a point of one box's face plane, that face is edge-on and the corner where another box's edge crosses its line passes from one of its edges to the adjacent one.

    Tests: the lines of a convex face's plane through the point where a
    scene edge pierces it, grazing across the face (the degenerate EEE
    surface of that edge and two edges of the face meeting at a vertex,
    whose other part is the EV plane of the edge and the vertex).  The
    boxes are boxes 32, 92, 114 and 141 of renderer/random_crowd.cpp's crowd
    of 160 (seed 1), each the local box [x0, x1] x [y0, y1] x [z0, z1] placed
    by its frame as a node matrix (rotation columns, origin), over the
    crowd's 6 x 6 m floor and 1.6 m square light at y = 2.6; the corner lies
    on box 141's side face.
    """
    frames = [  # origin, rotation columns x, y, z, box extents (x0, x1, y0, y1, z0, z1)
        ((1.8481268882751465, 1.4178163528442385, 1.0207338333129883),
         (0.47559200046252043, 0.8697992661239019, 0.1313829735786945),
         (-0.075226110282247238, 0.18902325692497596, -0.97908694234642812),
         (-0.87644354149475112, 0.45576248747762954, 0.15532956441174467),
         (-0.36052529811859135, 0, 0, 0.29950454235076907, 0, 0.38770413398742676)),
        ((1.6262087821960449, 0.44466505050659183, 0.40271639823913574),
         (-0.78037940799587024, -0.28747529746040845, -0.55530706183702072),
         (-0.26234546513965196, 0.95663831491600337, -0.126562203502188),
         (0.56761151899576057, 0.046915751989276347, -0.82195868248872828),
         (-0.49170718193054197, 0, 0, 0.19816718101501465, -0.34331881999969482, 0)),
        ((1.0259895324707031, 0.87509136199951176, 0.19945335388183594),
         (0.92459239915391533, 0.065907368505844527, -0.37521342487102155),
         (0.069409541135883712, 0.93929139262751604, 0.33602677770553885),
         (0.37458138104571209, -0.33673119622704456, 0.86388708200863296),
         (0, 0.42944633960723877, 0, 0.32530906200408938, 0, 0.47881743907928465)),
        ((1.7431752681732178, 0.67589263916015629, 1.0468475818634033),
         (0.60023818612582325, -0.72982174804596656, -0.32722215083259765),
         (0.48591549118903327, 0.65770975027225886, -0.57559014916807227),
         (0.63529540793154027, 0.18648887493878211, 0.74941420068288356),
         (0, 0.3342317581176758, 0, 0.22068595886230469, 0, 0.21690616607666016)),
    ]
    return crowd_boxes_scene("face_edge_on_corner", frames)


def scene_eee_across_merged_face():
    """Five rotated boxes of a random crowd; an EEE curve of a light edge and two other boxes' edges crosses the top of two boxes that share a whole face, whose coplanar tops merge into one face split by their shared edge.

    Tests: the EEE caster's landing test across the edge inside the merged
    face (the two boxes' shared edge, a diagonal of the face's triangles,
    eee_caster.cpp): taken as the face's border, a line through it landed
    in neither triangle, the curve of <light edge 1, E172, E229> had a
    2.6e-8 hole there (the snap band is 1.7e-8), and the regions on its
    two sides were one, with the structure of one side.  The boxes are
    boxes 11, 12, 14, 19 and 20 of renderer/random_crowd.cpp's crowd of 40
    (seed 15; 11 and 12 share their faces x = 0, 19 and 20 likewise), each
    the local box [x0, x1] x [y0, y1] x [z0, z1] placed by its frame as a
    node matrix (rotation columns, origin), over the crowd's 6 x 6 m floor
    and 1.6 m square light at y = 2.6.
    """
    frames = [  # origin, rotation columns x, y, z, box extents (x0, x1, y0, y1, z0, z1)
        ((-0.39668560028076172, 0.98511323928833017, 0.66924023628234863),
         (0.99605550608458959, -0.029465440633671371, -0.083697172036071757),
         (0.027378757871034661, 0.99928770457515592, -0.025970889517979399),
         (0.084402798626653744, 0.023576922894632001, 0.99615274746938742),
         (0, 0.32203791141510008, 0, 0.26828479766845703, 0, 0.32194714546203618)),
        ((-0.39668560028076172, 0.98511323928833017, 0.66924023628234863),
         (0.99605550608458959, -0.029465440633671371, -0.083697172036071757),
         (0.027378757871034661, 0.99928770457515592, -0.025970889517979399),
         (0.084402798626653744, 0.023576922894632001, 0.99615274746938742),
         (-0.37337808609008794, 0, 0, 0.26828479766845703, 0, 0.32194714546203618)),
        ((0.26967644691467285, 1.4204966545104982, 0.33399128913879395),
         (-0.11095182378892968, 0.86256757379773685, -0.49362624872528438),
         (-0.57488009032244436, 0.34945700090960974, 0.7398599098924874),
         (0.81068031587597378, 0.36586470880360555, 0.45710003314732384),
         (0, 0.31940205097198487, 0, 0.30361256599426267, 0, 0.3226138830184937)),
        ((-0.23305940628051758, 1.3776883125305177, 0.22267580032348633),
         (0.97913315855987493, 0.13923798892526607, -0.14802378271281413),
         (-0.098713260984330739, 0.96255711927226806, 0.25246679830051333),
         (0.17763431513759476, -0.23258670335666257, 0.95621622842706322),
         (0, 0.22453501224517824, 0, 0.27893285751342778, 0, 0.3378120422363281)),
        ((-0.23305940628051758, 1.3776883125305177, 0.22267580032348633),
         (0.97913315855987493, 0.13923798892526607, -0.14802378271281413),
         (-0.098713260984330739, 0.96255711927226806, 0.25246679830051333),
         (0.17763431513759476, -0.23258670335666257, 0.95621622842706322),
         (-0.14459731578826907, 0, 0, 0.27893285751342778, 0, 0.3378120422363281)),
    ]
    return crowd_boxes_scene("eee_across_merged_face", frames)


def scene_shared_face_boxes():
    """Two rotated boxes of a random crowd sharing a whole face: their coplanar tops, bottoms and sides merge into one face each across the shared face's edges, and the shared face is two coincident faces back to back inside the union.

    Tests: the shared face's four edges lie inside the union's faces
    (polyhedra.cpp marks them flat) and cast nothing; their two faces alone
    (coplanar, opposite normals) made them convex or reflex by the sign of a
    rounding, and taken as convex here they generated 16 EV curves along
    the union's faces' planes, each coinciding with a curve of the union's
    real edges but naming a shared-face edge.  The boxes are boxes 15 and
    16 of renderer/random_crowd.cpp's crowd of 40 (seed 4; 16 shares 15's
    face x = 0 whole), each the local box [x0, x1] x [y0, y1] x [z0, z1]
    placed by its frame as a node matrix (rotation columns, origin), over
    the crowd's 6 x 6 m floor and 1.6 m square light at y = 2.6.
    """
    frames = [  # origin, rotation columns x, y, z, box extents (x0, x1, y0, y1, z0, z1)
        ((0.25333094596862793, 0.73786888122558603, -0.27385544776916504),
         (0.91553233346222584, 0.032223356383236236, 0.40095162013466235),
         (-0.13457992169658062, 0.96387965212617288, 0.22983529079162351),
         (-0.3790630436502006, -0.26438167773226429, 0.88679960386669054),
         (0, 0.11910555362701417, 0, 0.46129195690155034, 0, 0.2402448892593384)),
        ((0.25333094596862793, 0.73786888122558603, -0.27385544776916504),
         (0.91553233346222584, 0.032223356383236236, 0.40095162013466235),
         (-0.13457992169658062, 0.96387965212617288, 0.22983529079162351),
         (-0.3790630436502006, -0.26438167773226429, 0.88679960386669054),
         (-0.43858795166015629, 0, 0, 0.46129195690155034, 0, 0.2402448892593384)),
    ]
    return crowd_boxes_scene("shared_face_boxes", frames)


def scene_corner_on_edge_coplanar():
    """Four rotated boxes of a random crowd; one box's corner lies on another's edge, two of their faces coplanar (the smaller shares part of the larger's face), and the EV surfaces of that corner with two other boxes' edges bound shadows on the floor.

    Tests: an EV fan from the light through a vertex that lies on another
    solid's edge (ev_fan_cast.cpp): its lines touch that solid's faces at
    the vertex, which is no block, so the EV curves of the corner with the
    other boxes' edges are cast.  Taken as blocked, those curves were
    missing and the regions beside them mixed two structures.  The boxes
    are boxes 15, 16, 45 and 56 of renderer/random_crowd.cpp's crowd of 80
    (seed 6; 16 is 15's partner sharing part of its face x = 0, so 16's
    corner (0, h, d2) lies on 15's edge x = 0, y = h), each the local box
    [x0, x1] x [y0, y1] x [z0, z1] placed by its frame as a node matrix
    (rotation columns, origin), over the crowd's 6 x 6 m floor and 1.6 m
    square light at y = 2.6.
    """
    frames = [  # origin, rotation columns x, y, z, box extents (x0, x1, y0, y1, z0, z1)
        ((-1.7456216812133789, 1.2357737541198732, 0.81236505508422852),
         (-0.55502532887108047, 0.26809176103285942, -0.78744758046351837),
         (0.8263504142176501, 0.069188659135322461, -0.55888990183163501),
         (-0.095351335773900314, -0.96090568585754388, -0.25993919606857363),
         (0, 0.13551015853881837, 0, 0.12481243610382081, 0, 0.49562165737152097)),
        ((-1.7456216812133789, 1.2357737541198732, 0.81236505508422852),
         (-0.55502532887108047, 0.26809176103285942, -0.78744758046351837),
         (0.8263504142176501, 0.069188659135322461, -0.55888990183163501),
         (-0.095351335773900314, -0.96090568585754388, -0.25993919606857363),
         (-0.17179951667785645, 0, 0, 0.12481243610382081, 0, 0.15805530548095703)),
        ((-1.8529834747314453, 0.47706489562988286, 0.32608270645141602),
         (0.74467816082282778, -0.24176448951475005, 0.62209675164173861),
         (-0.1089505814028387, 0.87555000396288341, 0.47068244217580313),
         (-0.6584711137214101, -0.41828473815125877, 0.62566258496430704),
         (0, 0.31297388076782229, 0, 0.40320389270782475, 0, 0.15922558307647705)),
        ((-1.896277904510498, 0.15136146545410156, 1.0342128276824951),
         (-0.42417240264135964, -0.88267750879091755, 0.20238129437306213),
         (-0.075759411471152005, -0.18811069180558482, -0.9792215679824301),
         (0.90240693947409389, -0.4306910529638201, 0.012920235520880619),
         (-0.10643570423126221, 0, -0.31860294342041018, 0, -0.46646482944488532, 0)),
    ]
    return crowd_boxes_scene("corner_on_edge_coplanar", frames)


def scene_contact_sliver():
    """Three rotated boxes of a random crowd; two share exactly one corner, their coplanar faces touching only there, and across that plane a sliver of the light opens between the two boxes' edges, closed by the light's edge.

    Tests: the traversal across a curve where a face turns edge-on at a
    vertex it shares with a coplanar face of another solid
    (Context::opens_contact_sliver, backprojection_traversal.cpp): the new
    piece of the light is bounded by edges no crossed curve involves, so
    no candidate holds it and the oracle gives the region's structure.
    Derived instead, floor regions beyond miss the piece (L1 S20 S42, two
    edges at the shared corner and the light's edge) and their light is up
    to 0.6% low; with the two boxes alone the walk happens to derive them
    right.  The boxes are boxes 0, 7 and 8 of
    renderer/random_crowd.cpp's crowd of 16 (seed 13; 8 is 7's partner
    sharing its corner 0), each the local box [x0, x1] x [y0, y1] x
    [z0, z1] placed by its frame as a node matrix (rotation columns,
    origin), over the crowd's 6 x 6 m floor and 1.6 m square light at
    y = 2.6.
    """
    frames = [  # origin, rotation columns x, y, z, box extents (x0, x1, y0, y1, z0, z1)
        ((0.83969688415527344, 1.2621581077575685, -0.38260126113891602),
         (0.85734650122787504, 0.512117048246712, 0.051895141655034532),
         (-0.51473756934403425, 0.85326591552092967, 0.083561427201940514),
         (-0.0014871241094310955, -0.098353476325468286, 0.99515043192302277),
         (0, 0.24078779220581056, 0, 0.11765344142913819, 0, 0.44719884395599363)),
        ((1.5736417770385742, 1.4272272109985353, -0.17944860458374023),
         (0.095895914237007968, 0.97350905508067365, 0.20756708146664876),
         (-0.99497604714309584, 0.087725421688168562, 0.048238117719633183),
         (0.02875133464986622, -0.21115011263451175, 0.97703070099679279),
         (0, 0.30821681022644043, 0, 0.27751026153564451, 0, 0.26451947689056399)),
        ((1.5736417770385742, 1.4272272109985353, -0.17944860458374023),
         (0.095895914237007968, 0.97350905508067365, 0.20756708146664876),
         (-0.99497604714309584, 0.087725421688168562, 0.048238117719633183),
         (0.02875133464986622, -0.21115011263451175, 0.97703070099679279),
         (-0.42550556659698491, 0, -0.46447646617889404, 0, -0.26181674003601074, 0)),
    ]
    return crowd_boxes_scene("contact_sliver", frames)


def floor_under_square_light(name):
    """A scene with the box stack's 6 m square floor and 1 m square light at
    y = 3 (radiance 10), and its white material."""
    s = Scene(name)
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(3.0), white)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 1.0, 1.0, 3.0), light)
    return s, white


# Frames of some boxes of renderer/random_crowd.cpp's crowd of 80 (seed 4), by box:
# origin, rotation columns x, y, z, box extents (x0, x1, y0, y1, z0, z1).
CROWD_80_SEED_4 = {
    1: ((-0.46045446395874023, 1.3159323692321778, 0.58500146865844727),
        (-0.73490240389621964, -0.46118638712889926, 0.49721783261921609),
        (-0.62780065879319524, 0.18535773023491131, -0.75598203990636692),
        (0.2564854568321327, -0.86772670131162533, -0.42575295919636003),
        (0, 0.23635005950927734, 0, 0.21826303005218506, 0, 0.24132499694824219)),
    19: ((-0.77628755569458008, 0.62628812789916999, 0.56910991668701172),
         (0.96045914382108766, -0.15752155644926225, -0.22957611440275133),
         (-0.14138877013436674, 0.43438067661230195, -0.88956317564618759),
         (0.23984880389602631, 0.88684857052353683, 0.39493311361546385),
         (0, 0.44467878341674805, 0, 0.13930823802948, 0, 0.2264709234237671)),
    20: ((-0.77628755569458008, 0.62628812789916999, 0.56910991668701172),
         (0.96045914382108766, -0.15752155644926225, -0.22957611440275133),
         (-0.14138877013436674, 0.43438067661230195, -0.88956317564618759),
         (0.23984880389602631, 0.88684857052353683, 0.39493311361546385),
         (-0.28069262504577641, 0, -0.27760426998138432, 0, -0.39560413360595703, 0)),
    32: ((-0.27088236808776855, 0.92089939117431641, 0.73852062225341797),
         (0.15739958006346877, -0.39484695850296386, 0.90516366009512472),
         (0.52988820476008347, 0.80723353156294719, 0.25998560724883985),
         (-0.83333298425778124, 0.43871392145835869, 0.33628296487727349),
         (-0.42339065074920657, 0, 0, 0.46517531871795659, 0, 0.11304628849029541)),
    37: ((-0.46881961822509766, 1.1371886253356933, -0.17939281463623047),
         (0.69610955242273165, 0.64785393277025705, -0.30938127419082034),
         (-0.42978834552022566, 0.72122644923010515, 0.54324431611009216),
         (0.57507692448994274, -0.24518909177417733, 0.78049269067310467),
         (0, 0.15791487693786621, 0, 0.32815866470336919, 0, 0.2613495349884033)),
    58: ((-0.8157808780670166, 0.47938852310180669, 0.23290252685546875),
         (0.99781847168131577, 0.061302487722649894, 0.02450107284544048),
         (-0.059323318955405303, 0.99544299644435796, -0.074659123072757502),
         (-0.028966211344918259, 0.073042767122366473, 0.9969080763899093),
         (0, 0.37535953521728516, 0, 0.45031085014343264, 0, 0.26967802047729494)),
}


def scene_contact_plane_hole():
    """Four rotated boxes of a random crowd; two share exactly one corner, and across the plane of their coplanar faces a small hole of light opens between the two boxes' edges in that plane, closed at its ends by the edges of two other boxes.

    Tests: the traversal across any curve lying in the plane of two solids'
    faces that touch at a shared corner only (Context::opens_contact_sliver,
    backprojection_traversal.cpp), not only the face's edge-on fan at that
    corner: here the floor regions beyond are reached across the plane's
    other curves (the face's edge-on fan at another of its corners, the
    fans through where the other boxes' edges pierce the plane, EV curves
    of those edges with edges in the plane), none through the corner, and
    the hole (its four sides: one edge of each box) appears together with
    a silhouette edge passing to the face's other side: three changes at
    once, which no candidate makes.  Derived instead, the floor regions
    beyond miss the hole.  Boxes 1, 19, 20 and 58 of the crowd of 80
    (seed 4; 20 is 19's partner sharing its corner 0), as
    crowd_boxes_scene places them.
    """
    frames = [CROWD_80_SEED_4[b] for b in (1, 19, 20, 58)]
    return crowd_boxes_scene("contact_plane_hole", frames)


def scene_diagonal_box_corners():
    """Three boxes from a box stack's corner whose vertical edges lie in one vertical plane along the grid's diagonal (x - z = 1/4), their solids on both sides of it, under a square light.

    Tests: a plane holding three parallel scene edges, each grazed by the
    plane, with solids on both sides (sweep_degenerate_planes.cpp).  From a
    point of one of the edges the three edges' images lie on the plane's
    trace and the solids cover both sides of it, so no vertex of the
    backprojection shows where the light's edge crosses the trace, yet the
    lines in the plane graze all three boxes and reach the light: the D1
    plane of the lower box's edge x = -2.375 + 1/4, z = -2.375 and the
    right upper box's edge x = -1.25, z = -1.5, and the EV fans through
    their ends.  The lower box is [-2.375, -2.125] x [0.375, 0.6875] x
    [-2.375, -2.125]; the upper boxes [-1.75, -1.5] and [-1.25, -1] in x,
    [-1.75, -1.5] in z, [1, 1.3125] in y (the 10 x 10 x 2 box stack's
    corner, heights rounded to sixteenths, every coordinate exact in
    float32).  Light: 1 m square at y = 3; floor 6 m square.  The boxes'
    edges along x lie on shared lines (y = 1 or 1.3125, z = -1.75 or -1.5),
    so the oracle's label of a ring edge along such a line must be the edge
    whose segment holds it (backprojection.cpp, canonical_label): with the
    first edge on the line instead, the traversal labelled 23 of its 126
    regions with the other solid's edge (S38 for S26).  And two coincident
    curves, <LE0, E9 || E39> and <E30, E9, E39>, give birth to the
    quadrilateral L0 S39 S30 S9 (candidate_catalogue.hpp, quadrilaterals),
    which the probes miss: 2 regions lost it before.
    """
    s, white = floor_under_square_light("diagonal_box_corners")
    s.obj("lower", box(-2.375, -2.125, 0.375, 0.6875, -2.375, -2.125), white)
    s.obj("upper_left", box(-1.75, -1.5, 1.0, 1.3125, -1.75, -1.5), white)
    s.obj("upper_right", box(-1.25, -1.0, 1.0, 1.3125, -1.75, -1.5), white)
    return s


def scene_stack_edge_midpoint():
    """Three boxes of the 10 x 10 x 2 box stack (one lower, two upper) under its square light: where a lower box's top edge is seen from its midpoint, the light's corner lies exactly behind an upper box's vertical edge.

    Tests: a walk's sample that lies exactly on an event
    (sweep_edge_walk.cpp).  The lower box's top edge x = 0.375, z in
    [2.125, 2.375] (y = 0.6875) sees, past the upper box's vertical edge
    x = 0.25, z = 2, a triangle of the light between its edges z = 0.5 and
    x = -0.5 that shrinks to the light's corner (-0.5, 3, 0.5) at the top
    edge's midpoint z = 2.25 (the corner, the vertical edge and the
    midpoint are collinear in x and z whatever the heights) and is gone
    beyond it.  The walk's first sample is that midpoint: the light
    is hidden there, with no events.  The cast corner-edge surface cuts
    the edge at the same point in the next round, and the sample must not
    stand for the half where the triangle is, or the EEE surface of the
    light's edge z = 0.5, the top edge and the vertical edge (whose vertex
    the triangle's corner is) is never named.  Boxes [0.125, 0.375] x
    [0.375, 0.6875] x [2.125, 2.375] and [0.25, 0.5] x [1, 1.3125] x
    [1.25, 1.5] and [1.75, 2] (the stack's boxes (5, 8) of the lower and
    (5, 7), (5, 8) of the upper layer, the only ones between that edge and
    the light; heights in sixteenths, exact in float32); light 1 m square at
    y = 3; floor 6 m square.
    """
    s, white = floor_under_square_light("stack_edge_midpoint")
    s.obj("lower", box(0.125, 0.375, 0.375, 0.6875, 2.125, 2.375), white)
    s.obj("upper_near", box(0.25, 0.5, 1.0, 1.3125, 1.25, 1.5), white)
    s.obj("upper_far", box(0.25, 0.5, 1.0, 1.3125, 1.75, 2.0), white)
    return s


def scene_stack_diagonal_touching_images():
    """Thirteen boxes of the 10 x 10 x 2 box stack's corner near the diagonal x = z, under its square light, whose vertical edges lie in the planes x - z = +-1/4.

    Tests: collinear scene edges attached to a ring edge of the
    backprojection by the sweep's enumerator (sweep_backprojection.cpp).
    From a point of the lower box (2.25, 2.25)'s edge x = 2.375, z = 2.125
    the vertical edges in the plane x - z = 1/4 all project onto the plane's
    trace on the light; the ring edge there is labelled by the lowest segment
    holding it (backprojection.cpp, canonical_label), and the image of the
    upper box (1.375, 1.375)'s edge x = 1.5, z = 1.25 only touches that ring
    edge at its end, the vertex where the light's edge meets it.  The two
    vertical edges and the light's edge generate a D1 plane, which the sweep
    names only if the touching image is attached to the ring edge (and its
    mirror in the plane x = z likewise).  Lower boxes: centres (x, z) in
    {1.75, 2.25}^2, y in [0.375, 0.6875]; upper boxes: centres in {1.375,
    1.875, 2.375}^2, y in [1, 1.3125] (the stack's 0.25 m boxes, heights
    rounded to sixteenths, every coordinate exact in float32).  Light: 1 m
    square at y = 3; floor 6 m square.
    """
    s, white = floor_under_square_light("stack_diagonal_touching_images")
    for cx in (1.75, 2.25):
        for cz in (1.75, 2.25):
            s.obj("lower_%g_%g" % (cx, cz), box(cx - 0.125, cx + 0.125, 0.375, 0.6875, cz - 0.125, cz + 0.125), white)
    for cx in (1.375, 1.875, 2.375):
        for cz in (1.375, 1.875, 2.375):
            s.obj("upper_%g_%g" % (cx, cz), box(cx - 0.125, cx + 0.125, 1.0, 1.3125, cz - 0.125, cz + 0.125), white)
    return s


def bar_z(corners_xy, z0, z1):
    """Closed bar along Z over the convex polygon `corners_xy` [(x, y), ...]
    from z0 to z1: two end caps and one quad per side, outward normals."""
    return extrusion([(x, y, z0) for x, y in corners_xy], [(x, y, z1) for x, y in corners_xy])


def scene_same_side_parallel_edges():
    """Three long bars along Z of diamond cross-section whose corner edges lie in the plane x = 0, two with their solids on the -x side and one, nearest the floor, on the +x side, under a square light.

    Tests: the lemma behind the opposite-side-only D1 pairs of planes holding
    three or more parallel grazed edges (sweep_degenerate_planes.cpp,
    parallel_edge_plane_fans).  Every line in x = 0 from the floor to the
    light crosses all three corner edges (y = 2.25 and 1.75 on the -x side,
    y = 1 on the +x side, the bars z in [-2, 2]).  Seen from just off the
    plane, the light's part next to the plane's trace is bounded only by one
    -x edge and one +x edge (the nearest -x edge, y = 1.75, and the +x edge,
    on the side where it opens), never by the two -x edges together, so their
    D1 plane bounds nothing.  Diamond half-diagonal 1/8; light 1 m square at
    y = 3; floor 6 m square.
    """
    s, white = floor_under_square_light("same_side_parallel_edges")
    r = 0.125
    for name, side, yc in (("far_left", -1, 2.25), ("near_left", -1, 1.75), ("right", 1, 1.0)):
        corners = [(0.0, yc), (side * r, yc + r), (side * 2 * r, yc), (side * r, yc - r)]
        s.obj(name, bar_z(corners, -2.0, 2.0), white)
    return s


def scene_face_edge_on_chain():
    """Four rotated boxes of a random crowd; one box's face turns edge-on where the light falls on another box, and its silhouette passes from one edge to a chain of two, one generator replaced by two at once.

    Tests: a four-sided face seen edge-on whose far chain has two edges
    over the light's chord (radiosity/src/traversal_context.hpp,
    face_trades_several): crossing its plane a visible piece's side E442
    becomes the two sides E435, E443, which no single change of the
    traversal makes, so the two-step candidates must be tried.  The boxes
    are boxes 1, 32, 37 and 58 of renderer/random_crowd.cpp's crowd of 80
    (seed 4), each the local box [x0, x1] x [y0, y1] x [z0, z1] placed by
    its frame as a node matrix (rotation columns, origin), over the crowd's
    6 x 6 m floor and 1.6 m square light at y = 2.6; box 37's face turns
    edge-on, seen from box 58's side face.  In this extract the walk reaches
    that region from its other side, so its structures are right with or
    without the rule: Traversal.FourSidedFaceEdgeOnTradesSeveralGenerators
    checks the rule on the region's curves, RandomCrowd.Crowd80Seed4 the
    walk in the whole crowd.
    """
    frames = [CROWD_80_SEED_4[b] for b in (1, 32, 37, 58)]
    return crowd_boxes_scene("face_edge_on_chain", frames)


def scene_partly_shared_edge():
    """Two rotated boxes sharing part of an edge: the smaller box's corner lies exactly inside the other box's edge (as random crowds' boxes sharing part of a face), under a square light.

    Tests: an EV event at a vertex through which another solid's edge
    passes (the critical line through the corner meets that edge too, so
    both boxes' edges bound the new visible piece of the light).  Both
    boxes are in one rotated frame, R = quaternion (2, 3, 1, 1) / 15 (rows
    (11, 2, 10), (10, -5, -10), (2, 14, -5) / 15), origin (-17, 59, 47) / 64;
    in units of 15/1024 box A is [0, 10] x [0, 34] x [0, 17] and box B
    [-29, 0] x [0, 32] x [0, 8], so B's corners (0, 32, 0) and (0, 0, 8)
    lie inside A's edges along y and z.  Every coordinate is a multiple of
    1/1024 (exact in float32).  Light: 1.625 m square at y = 2.625.
    """
    s = Scene("partly_shared_edge")
    white = s.material("white", WHITE)
    s.obj("floor", floor_quad(3.0), white)
    light = s.light_material("light", (10.0, 10.0, 10.0))
    s.obj("light", ceiling_light(0.0, 0.0, 1.625, 1.625, 2.625), light)
    ex, ey, ez = (11, 10, 2), (2, -5, 14), (10, -10, -5)   # columns of 15 R
    origin = (-17 * 16, 59 * 16, 47 * 16)                   # in 1/1024

    def corner(a, b, c):
        return tuple((origin[i] + a * ex[i] + b * ey[i] + c * ez[i]) / 1024 for i in range(3))

    def rotated_box(x0, x1, y0, y1, z0, z1):
        p = {(i, j, k): corner(x, y, z) for i, x in enumerate((x0, x1))
             for j, y in enumerate((y0, y1)) for k, z in enumerate((z0, z1))}
        quads = [[p[0, 0, 0], p[0, 1, 0], p[0, 1, 1], p[0, 0, 1]], [p[1, 0, 0], p[1, 1, 0], p[1, 1, 1], p[1, 0, 1]],
                 [p[0, 0, 0], p[1, 0, 0], p[1, 0, 1], p[0, 0, 1]], [p[0, 1, 0], p[1, 1, 0], p[1, 1, 1], p[0, 1, 1]],
                 [p[0, 0, 0], p[1, 0, 0], p[1, 1, 0], p[0, 1, 0]], [p[0, 0, 1], p[1, 0, 1], p[1, 1, 1], p[0, 1, 1]]]
        return convex_solid(quads)

    s.obj("box_a", rotated_box(0, 10, 0, 34, 0, 17), white)
    s.obj("box_b", rotated_box(-29, 0, 0, 32, 0, 8), white)
    return s


# (relative path, builder, format); format is "gltf", "gltf+bin" or "glb".

# ---------------------------------------------------------------------------
# The furnished room (generated by tools/setup.sh, not committed: ~0.8 MB)
# ---------------------------------------------------------------------------

def rotate_y(p, degrees, centre):
    """Rotate point p about the vertical axis through `centre`."""
    a = math.radians(degrees)
    c, s_ = math.cos(a), math.sin(a)
    x, z = p[0] - centre[0], p[2] - centre[2]
    return (centre[0] + c * x + s_ * z, p[1], centre[2] - s_ * x + c * z)


def rotate_z(p, degrees, centre):
    """Rotate point p about the axis parallel to Z through `centre`."""
    a = math.radians(degrees)
    c, s_ = math.cos(a), math.sin(a)
    x, y = p[0] - centre[0], p[1] - centre[1]
    return (centre[0] + c * x - s_ * y, centre[1] + s_ * x + c * y, p[2])


def transformed(polygons, fn):
    """Apply fn to every vertex and re-orient each face outward from the
    solid's centre (fn is a rigid motion, so convexity is kept)."""
    moved = [[fn(p) for p in poly] for poly in polygons]
    return convex_solid(moved)


def cylinder_y(cx, cz, r, y0, y1, segments):
    """Closed vertical cylinder (a prism over a regular polygon)."""
    base = [(cx + r * math.cos(2 * math.pi * k / segments),
             cz + r * math.sin(2 * math.pi * k / segments)) for k in range(segments)]
    return prism(base, y0, y1)


def chamfered_box(x0, x1, y0, y1, z0, z1, r):
    """Closed box with every edge and corner chamfered by r: 6 faces, 12 edge
    strips, 8 corner triangles (a cushion)."""
    c = ((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2)
    h = ((x1 - x0) / 2, (y1 - y0) / 2, (z1 - z0) / 2)
    polys = []
    def pt(sx, sy, sz, dx, dy, dz):
        return (c[0] + sx * (h[0] - dx), c[1] + sy * (h[1] - dy), c[2] + sz * (h[2] - dz))
    signs = (-1, 1)
    for axis in range(3):  # the 6 main faces
        for sa in signs:
            o = [(axis + 1) % 3, (axis + 2) % 3]
            quad_pts = []
            for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                sg = [0, 0, 0]; d = [r, r, r]
                sg[axis] = sa; d[axis] = 0
                sg[o[0]] = su; sg[o[1]] = sv
                quad_pts.append(pt(sg[0], sg[1], sg[2], d[0], d[1], d[2]))
            polys.append(quad_pts)
    for axis in range(3):  # the 12 edge strips along `axis`
        o = [(axis + 1) % 3, (axis + 2) % 3]
        for su in signs:
            for sv in signs:
                strip = []
                for sa in (-1, 1):
                    for first in (True, False):
                        sg = [0, 0, 0]; d = [0, 0, 0]
                        sg[axis] = sa; d[axis] = r
                        sg[o[0]] = su; sg[o[1]] = sv
                        d[o[0]] = 0 if first else r
                        d[o[1]] = r if first else 0
                        strip.append(pt(sg[0], sg[1], sg[2], d[0], d[1], d[2]))
                polys.append([strip[0], strip[1], strip[3], strip[2]])
    for sx in signs:  # the 8 corner triangles
        for sy in signs:
            for sz in signs:
                polys.append([pt(sx, sy, sz, 0, r, r), pt(sx, sy, sz, r, 0, r), pt(sx, sy, sz, r, r, 0)])
    return convex_solid(polys)


def scene_furnished_room():
    """A furnished living/dining room (6 x 2.8 x 5 m, 10.5k faces after merging, 22k triangles, 23 lights): a window light behind a frame and blinds, six ceiling panels, a lamp with a curved emissive shade, a dining table with six chairs (legs, slats), a sofa with cushions, bookcases full of books, a radiator, a plant, a camera; the realistic benchmark scene.

    Generated by tools/setup.sh into scenes/large/ (not committed: the
    binary is ~0.8 MB).  Room x in [0, 6], y in [0, 2.8], z in [0, 5]; the
    walls face into the room.  The window is a hole in the wall x = 0 (the
    wall is four quads around it) with a light quad 2 cm outside it facing
    +x, a frame with mullions and 24 tilted blind slats in front.  The
    ceiling panels are 0.6 m squares 1 mm under the ceiling facing down; the
    lamp shade on the sideboard is a 16-sided emissive cylinder facing out
    (one light per planar strip).  Furniture rests exactly on the floor or
    on shelves (contacts); books have random widths, heights, colours and a
    few lean on their neighbours.  Deterministic (fixed random seed).
    """
    import random
    rng = random.Random(15)
    s = Scene("furnished_room")
    W, H, D = 6.0, 2.8, 5.0
    wall = s.material("wall", (0.75, 0.73, 0.68))
    ceiling_m = s.material("ceiling", (0.82, 0.82, 0.8))
    floor_m = s.material("floor_oak", (0.45, 0.3, 0.18))
    wood = s.material("walnut", (0.3, 0.18, 0.1))
    pale = s.material("birch", (0.7, 0.58, 0.42))
    fabric = s.material("sofa_fabric", (0.25, 0.32, 0.45))
    cushion_m = s.material("cushion", (0.6, 0.35, 0.25))
    metal = s.material("radiator", (0.85, 0.85, 0.85))
    frame_m = s.material("window_frame", (0.9, 0.9, 0.88))
    leaf_m = s.material("leaf", (0.1, 0.35, 0.08))
    pot_m = s.material("terracotta", (0.55, 0.25, 0.15))
    book_palette = [(0.55, 0.1, 0.08), (0.1, 0.2, 0.45), (0.12, 0.35, 0.15), (0.7, 0.6, 0.3),
                    (0.2, 0.2, 0.22), (0.6, 0.6, 0.55), (0.45, 0.2, 0.4), (0.75, 0.4, 0.1)]
    books_m = [s.material("book%d" % i, c) for i, c in enumerate(book_palette)]

    groups = {}  # material -> faces (one mesh per material keeps the file small)
    def put(material, faces):
        groups.setdefault(material, []).extend(faces)

    # Room: floor, ceiling, walls facing in; window hole in x = 0.
    put(floor_m, [rect_y(0, W, 0, D, 0.0, UP)])
    put(ceiling_m, [rect_y(0, W, 0, D, H, DOWN)])
    put(wall, [rect_x(W, 0, H, 0, D, (-1, 0, 0)), rect_z(0, 0, W, 0, H, (0, 0, 1)),
               rect_z(D, 0, W, 0, H, (0, 0, -1))])
    wy0, wy1, wz0, wz1 = 0.9, 2.3, 1.2, 3.4
    put(wall, [rect_x(0, 0, wy0, 0, D, (1, 0, 0)), rect_x(0, wy1, H, 0, D, (1, 0, 0)),
               rect_x(0, wy0, wy1, 0, wz0, (1, 0, 0)), rect_x(0, wy0, wy1, wz1, D, (1, 0, 0))])
    # Window frame: sill, head, jambs and a cross of mullions, 5 cm deep into the room.
    fd = 0.05
    frame = [box(0, fd, wy0 - 0.04, wy0, wz0 - 0.04, wz1 + 0.04), box(0, fd, wy1, wy1 + 0.04, wz0 - 0.04, wz1 + 0.04),
             box(0, fd, wy0, wy1, wz0 - 0.04, wz0), box(0, fd, wy0, wy1, wz1, wz1 + 0.04),
             box(0, fd, wy0, wy1, (wz0 + wz1) / 2 - 0.02, (wz0 + wz1) / 2 + 0.02),
             box(0, fd, (wy0 + wy1) / 2 - 0.02, (wy0 + wy1) / 2 + 0.02, wz0, wz1)]
    for f in frame:
        put(frame_m, f)
    # Blinds: 24 slats tilted 35 degrees about their long axis (z), 10 cm into the room.
    for k in range(24):
        y = wy1 - 0.03 - k * (wy1 - wy0 - 0.06) / 23
        slat = box(0.08, 0.14, y - 0.002, y + 0.002, wz0 + 0.01, wz1 - 0.01)
        put(frame_m, transformed(slat, lambda p, y=y: rotate_z(p, 35.0, (0.11, y, 0))))
    window = s.light_material("window", (5.0, 6.0, 7.5))
    s.obj("window_light", [rect_x(-0.02, wy0, wy1, wz0, wz1, (1, 0, 0))], window)
    panel = s.light_material("ceiling_panel", (6.0, 5.5, 4.6))
    for i, (px, pz) in enumerate([(1.5, 1.25), (3.0, 1.25), (4.5, 1.25), (1.5, 3.75), (3.0, 3.75), (4.5, 3.75)]):
        s.obj("ceiling_panel%d" % i, ceiling_light(px, pz, 0.6, 0.6, H - 0.001), panel)

    # Dining table (centre 3.2, 2.4) with round legs, six chairs around it.
    tx, tz, tw, td, th = 3.2, 2.4, 1.6, 0.9, 0.75
    put(wood, box(tx - tw / 2, tx + tw / 2, th - 0.04, th, tz - td / 2, tz + td / 2))
    for sx in (-1, 1):
        for sz in (-1, 1):
            put(wood, cylinder_y(tx + sx * (tw / 2 - 0.08), tz + sz * (td / 2 - 0.08), 0.03, 0.0, th - 0.04, 24))

    def chair(cx, cz, yaw):
        parts = []
        sw, sh = 0.44, 0.45
        parts.append(box(cx - sw / 2, cx + sw / 2, sh - 0.04, sh, cz - sw / 2, cz + sw / 2))  # seat
        for lx in (-1, 1):
            for lz in (-1, 1):
                parts.append(cylinder_y(cx + lx * (sw / 2 - 0.03), cz + lz * (sw / 2 - 0.03), 0.018, 0.0, sh - 0.04, 12))
        bz = cz + sw / 2 - 0.03  # the back, at +z before the yaw
        for lx in (-1, 1):
            parts.append(box(cx + lx * (sw / 2 - 0.03) - 0.018, cx + lx * (sw / 2 - 0.03) + 0.018, sh, 0.95,
                             bz - 0.018, bz + 0.018))
        parts.append(box(cx - sw / 2 + 0.048, cx + sw / 2 - 0.048, 0.87, 0.93, bz - 0.012, bz + 0.012))  # top rail
        for k in range(5):  # slats
            x = cx - 0.14 + k * 0.07
            parts.append(box(x - 0.012, x + 0.012, sh, 0.87, bz - 0.008, bz + 0.008))
        for p in parts:
            put(pale, transformed(p, lambda q: rotate_y(q, yaw, (cx, 0, cz))))

    for k, (cx, cz, yaw) in enumerate([(tx - 0.45, tz - 0.72, 180), (tx + 0.45, tz - 0.72, 180),
                                       (tx - 0.45, tz + 0.72, 0), (tx + 0.45, tz + 0.72, 0),
                                       (tx - 1.12, tz, 270), (tx + 1.12, tz, 90)]):
        chair(cx, cz, yaw + rng.uniform(-6, 6))

    # Sofa along the wall z = 5 (x in [0.9, 3.1]), facing -z, with a coffee table.
    sx0, sx1, sz0, sz1 = 0.9, 3.1, 4.05, 4.95
    put(fabric, box(sx0 + 0.2, sx1 - 0.2, 0.08, 0.42, sz0, sz1))                    # base
    put(fabric, box(sx0 + 0.2, sx1 - 0.2, 0.42, 0.85, sz1 - 0.2, sz1))              # back
    for ax0 in (sx0, sx1 - 0.2):                                                     # arms
        put(fabric, box(ax0, ax0 + 0.2, 0.08, 0.55, sz0, sz1))
        arc = [(ax0 + 0.1 + 0.1 * math.cos(math.pi * k / 32), 0.55 + 0.1 * math.sin(math.pi * k / 32))
               for k in range(33)]
        # The arm's rounded top: a half cylinder along z (a convex prism on the arc).
        top = [[(x, y, sz0) for x, y in arc], [(x, y, sz1) for x, y in arc]]
        sides = [[(arc[k][0], arc[k][1], sz0), (arc[k + 1][0], arc[k + 1][1], sz0),
                  (arc[k + 1][0], arc[k + 1][1], sz1), (arc[k][0], arc[k][1], sz1)] for k in range(32)]
        bottom = [[(ax0, 0.55, sz0), (ax0 + 0.2, 0.55, sz0), (ax0 + 0.2, 0.55, sz1), (ax0, 0.55, sz1)]]
        put(fabric, convex_solid(top + sides + bottom))
    for k in range(3):
        x0 = sx0 + 0.2 + k * (sx1 - sx0 - 0.4) / 3
        x1 = x0 + (sx1 - sx0 - 0.4) / 3
        put(cushion_m, chamfered_box(x0 + 0.005, x1 - 0.005, 0.42, 0.56, sz0 + 0.02, sz1 - 0.2, 0.03))
        put(cushion_m, chamfered_box(x0 + 0.01, x1 - 0.01, 0.56, 0.84, sz1 - 0.36, sz1 - 0.2, 0.03))
    for sx in (sx0 + 0.05, sx1 - 0.09):                                              # feet
        for sz in (sz0 + 0.05, sz1 - 0.09):
            put(wood, box(sx, sx + 0.04, 0.0, 0.08, sz, sz + 0.04))
    put(pale, box(1.4, 2.6, 0.36, 0.4, 3.3, 3.8))                                    # coffee table
    for lx in (1.45, 2.51):
        for lz in (3.35, 3.71):
            put(pale, box(lx, lx + 0.04, 0.0, 0.36, lz, lz + 0.04))

    # Bookcases: four along the wall x = 6, three along z = 0; each 0.9 m wide,
    # 2 m tall, six shelves of books.
    def bookcase(origin, axis_u, n_face):
        """origin: the case's corner on the floor at the wall; axis_u: the unit
        vector along its width; n_face: the direction it faces (into the room)."""
        cw, ch, cd, t = 0.9, 2.0, 0.32, 0.02
        def at(u, y, v):  # u along the width, v out of the wall
            return (origin[0] + axis_u[0] * u + n_face[0] * v, y, origin[2] + axis_u[2] * u + n_face[2] * v)
        def case_box(u0, u1, y0, y1, v0, v1):
            pts = [at(u, y, v) for u in (u0, u1) for y in (y0, y1) for v in (v0, v1)]
            xs = [p[0] for p in pts]; zs = [p[2] for p in pts]
            return box(min(xs), max(xs), y0, y1, min(zs), max(zs))
        put(wood, case_box(0, t, 0, ch, 0, cd))
        put(wood, case_box(cw - t, cw, 0, ch, 0, cd))
        put(wood, case_box(t, cw - t, ch - t, ch, 0, cd))
        put(wood, case_box(t, cw - t, 0, 0.08, 0, cd))
        put(wood, case_box(t, cw - t, 0.08, ch - t, 0, 0.01))
        shelf_y = [0.08 + k * 0.315 for k in range(6)]
        for y in shelf_y[1:]:
            put(wood, case_box(t, cw - t, y - t, y, 0.01, cd))
        for y in shelf_y:
            u = t + 0.005
            while True:
                bw = rng.uniform(0.012, 0.035)
                bh = rng.uniform(0.17, 0.28)
                bd = rng.uniform(0.15, 0.24)
                if u + bw > cw - t - 0.04:
                    break
                book = case_box(u, u + bw, y, y + bh, 0.02, 0.02 + bd)
                put(books_m[rng.randrange(len(books_m))], book)
                u += bw + rng.uniform(0.0, 0.004)
            # The last book stands on its bottom edge and leans on the side wall.
            bw, bh, space = 0.03, 0.24, cw - t - u - 0.002
            if space > bw + 0.01:
                lean = 0.0
                while lean < 60 and bh * math.sin(math.radians(lean + 1)) + bw * math.cos(math.radians(lean + 1)) < space:
                    lean += 1
                pivot_u = u + 0.001 + bw
                def tilt(p, a=math.radians(lean), pu=pivot_u, y=y):
                    du = (p[0] - origin[0]) * axis_u[0] + (p[2] - origin[2]) * axis_u[2] - pu
                    dv = (p[0] - origin[0]) * n_face[0] + (p[2] - origin[2]) * n_face[2]
                    dy = p[1] - y
                    du, dy = du * math.cos(a) + dy * math.sin(a), -du * math.sin(a) + dy * math.cos(a)
                    return at(pu + du, y + dy, dv)
                book = case_box(u + 0.001, pivot_u, y, y + bh, 0.03, 0.2)
                put(books_m[rng.randrange(len(books_m))], transformed(book, tilt))
    for k in range(4):
        bookcase((W, 0, 0.4 + k * 0.95), (0, 0, 1), (-1, 0, 0))
    for k in range(3):
        bookcase((2.7 + k * 0.95, 0, 0), (1, 0, 0), (0, 0, 1))

    # Radiator under the window: 24 fins on two feet.
    for k in range(24):
        z = wz0 + 0.1 + k * (wz1 - wz0 - 0.2) / 23
        put(metal, box(0.06, 0.14, 0.15, 0.75, z - 0.015, z + 0.015))
    # Sideboard along z = 0 (x in [0.6, 2.6]) with twelve round knobs and a lamp.
    put(wood, box(0.6, 2.6, 0.1, 0.85, 0.0, 0.45))
    for fx in (0.62, 2.54):
        for fz in (0.02, 0.39):
            put(wood, box(fx, fx + 0.04, 0.0, 0.1, fz, fz + 0.04))
    for k in range(6):
        for row in (0.35, 0.65):
            x = 0.78 + k * 0.33
            knob = prism([(x + 0.015 * math.cos(2 * math.pi * i / 12), 0.45 + 0.015 * math.sin(2 * math.pi * i / 12))
                          for i in range(12)], 0, 0.02)
            # A knob on the front (z = 0.45): the prism turned to point along +z.
            put(metal, transformed(knob, lambda p, x=x, row=row: (p[0], row + (p[2] - 0.45), 0.45 + p[1])))
    put(pot_m, cylinder_y(1.0, 0.22, 0.07, 0.85, 0.87, 16))                        # lamp base
    put(metal, cylinder_y(1.0, 0.22, 0.008, 0.87, 1.15, 8))                          # stem
    shade = s.light_material("lamp_shade", (3.0, 2.4, 1.6))
    shade_faces = []
    for k in range(16):  # 16 outward strips of a cylinder r = 0.12 around the stem top
        a0, a1 = 2 * math.pi * k / 16, 2 * math.pi * (k + 1) / 16
        p0 = (1.0 + 0.12 * math.cos(a0), 1.1, 0.22 + 0.12 * math.sin(a0))
        p1 = (1.0 + 0.12 * math.cos(a1), 1.1, 0.22 + 0.12 * math.sin(a1))
        out = (math.cos((a0 + a1) / 2), 0, math.sin((a0 + a1) / 2))
        shade_faces.append(quad(p0, p1, (p1[0], 1.3, p1[2]), (p0[0], 1.3, p0[2]), out))
    s.obj("lamp_shade", shade_faces, shade)
    # A plant in the corner: a pot and 60 leaves (thin tilted blades).
    put(pot_m, cylinder_y(5.35, 4.45, 0.18, 0.0, 0.4, 24))
    for k in range(60):
        a = 2 * math.pi * k / 60 + rng.uniform(-0.1, 0.1)
        tilt = rng.uniform(25, 60)
        length_ = rng.uniform(0.35, 0.7)
        blade = box(-0.02, 0.02, 0.0, length_, -0.003, 0.003)
        def place(p, a=a, tilt=tilt):
            q = rotate_z(p, -tilt, (0, 0, 0))
            q = rotate_y(q, math.degrees(a), (0, 0, 0))
            return (5.35 + q[0] * 0.6, 0.4 + q[1], 4.45 + q[2] * 0.6)
        put(leaf_m, transformed(blade, place))

    for material, faces in groups.items():
        s.obj(s.materials[material]["name"], faces, material)
    s.camera(eye=(5.6, 1.55, 4.7), target=(2.2, 0.85, 1.6), yfov=math.radians(62.0))
    return s


SCENES = [
    ("cornell.gltf", scene_cornell, "gltf"),
    ("single_occluder.gltf", scene_single_occluder, "gltf"),
    ("skew_bars.gltf", scene_skew_bars, "gltf"),
    ("boxes_on_floor.glb", scene_boxes_on_floor, "glb"),
    ("two_lights.gltf", scene_two_lights, "gltf+bin"),
    ("floor_box_bar.gltf", scene_floor_box_bar, "gltf"),
    ("hard/edge_in_light_plane.gltf", scene_edge_in_light_plane, "gltf"),
    ("hard/vertex_on_ev_plane.gltf", scene_vertex_on_ev_plane, "gltf"),
    ("hard/parallel_edges.gltf", scene_parallel_edges, "gltf"),
    ("hard/touching_light_plane.gltf", scene_touching_light_plane, "gltf"),
    ("hard/sliver.gltf", scene_sliver, "gltf"),
    ("hard/offset_1e4.gltf", scene_offset_1e4, "gltf"),
    ("hard/receiver_coplanar_with_light.gltf", scene_receiver_coplanar_with_light, "gltf"),
    ("hard/t_junctions.gltf", scene_t_junctions, "gltf"),
    ("hard/tilted_light.gltf", scene_tilted_light, "gltf"),
    ("hard/face_edge_on_hole.gltf", scene_face_edge_on_hole, "gltf"),
    ("hard/face_edge_on_corner.gltf", scene_face_edge_on_corner, "gltf"),
    ("hard/face_edge_on_chain.gltf", scene_face_edge_on_chain, "gltf"),
    ("hard/partly_shared_edge.gltf", scene_partly_shared_edge, "gltf"),
    ("hard/eee_across_merged_face.gltf", scene_eee_across_merged_face, "gltf"),
    ("hard/corner_on_edge_coplanar.gltf", scene_corner_on_edge_coplanar, "gltf"),
    ("hard/contact_sliver.gltf", scene_contact_sliver, "gltf"),
    ("hard/diagonal_box_corners.gltf", scene_diagonal_box_corners, "gltf"),
    ("hard/shared_edge_boxes.gltf", scene_shared_edge_boxes, "gltf"),
    ("hard/shared_face_boxes.gltf", scene_shared_face_boxes, "gltf"),
    ("hard/contact_plane_hole.gltf", scene_contact_plane_hole, "gltf"),
    ("open/flap_on_light.gltf", scene_flap_on_light, "gltf"),
    ("open/stack_edge_midpoint.gltf", scene_stack_edge_midpoint, "gltf"),
    ("open/same_side_parallel_edges.gltf", scene_same_side_parallel_edges, "gltf"),
    ("open/stack_diagonal_touching_images.gltf", scene_stack_diagonal_touching_images, "gltf"),
]

# Scenes too large to commit: written by tools/setup.sh (`make_scenes.py --large`).
LARGE_SCENES = [
    ("large/furnished_room.glb", scene_furnished_room, "glb"),
]


def write_readme(out_dir):
    lines = [
        "# Penumbra test scenes",
        "",
        "Generated by `tools/make_scenes.py` (run `python3 tools/make_scenes.py`",
        "from the repository root); do not edit the scene files by hand, and edit",
        "the scene docstrings in the script rather than this list.",
        "",
        "Conventions: metres, Y up, triangles only, float32 positions, one-sided",
        "faces wound counter-clockwise around their normal (solids outward, room",
        "walls inward, floors up, lights toward what they light), vertices split",
        "per face, diffuse reflectance in `baseColorFactor`, lights as emissive",
        "materials with `KHR_materials_emissive_strength` (radiance =",
        "`emissiveFactor * emissiveStrength`).  Scenes under `hard/` are",
        "degenerate configurations and have no camera (the renderer's default",
        "camera is used).  Scenes under `open/` are degenerate configurations too",
        "(no camera) where the σ-aspect graph's direct light equals the brute",
        "force at random points (`penumbra irradiance SCENE --check --random N`)",
        "but the traversal still derives some regions' structures differently",
        "from the brute force (an occluder edge on a light edge), so the tests",
        "that iterate `scenes/` and",
        "`scenes/hard/` leave them out; tests/test_exact_classes.cpp checks them.",
        "",
    ]
    for rel, builder, _ in SCENES:
        extra = " (+ `two_lights.bin`)" if rel == "two_lights.gltf" else ""
        summary = builder.__doc__.strip().splitlines()[0]
        lines.append("- `%s`%s — %s" % (rel, extra, summary))
    for rel, builder, _ in LARGE_SCENES:
        summary = builder.__doc__.strip().splitlines()[0]
        lines.append("- `%s` (not committed: `tools/setup.sh` generates it with "
                     "`python3 tools/make_scenes.py --large`) — %s" % (rel, summary))
    lines.append("")
    path = out_dir / "README.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    return path


# ---------------------------------------------------------------------------
# Checker: re-reads the files independently of the writer
# ---------------------------------------------------------------------------

class CheckError(Exception):
    pass


def require(cond, msg):
    if not cond:
        raise CheckError(msg)


def load_gltf(path):
    """Return (doc, [buffer bytes]) for a .gltf or .glb file."""
    raw = path.read_bytes()
    glb_bin = None
    if path.suffix == ".glb":
        require(len(raw) >= 20, "GLB too short")
        magic, version, total = struct.unpack_from("<4sII", raw, 0)
        require(magic == b"glTF" and version == 2, "bad GLB header")
        require(total == len(raw), "GLB length %d != file size %d" % (total, len(raw)))
        jlen, jtype = struct.unpack_from("<I4s", raw, 12)
        require(jtype == b"JSON" and jlen % 4 == 0, "bad GLB JSON chunk")
        doc = json.loads(raw[20:20 + jlen].decode("utf-8"))
        off = 20 + jlen
        if off < len(raw):
            blen, btype = struct.unpack_from("<I4s", raw, off)
            require(btype == b"BIN\0" and blen % 4 == 0, "bad GLB BIN chunk")
            require(off + 8 + blen == len(raw), "GLB BIN chunk length mismatch")
            glb_bin = raw[off + 8:off + 8 + blen]
    else:
        doc = json.loads(raw.decode("utf-8"))
    buffers = []
    for i, b in enumerate(doc.get("buffers", [])):
        uri = b.get("uri")
        if uri is None:
            require(i == 0 and glb_bin is not None, "buffer %d has no data" % i)
            data = glb_bin
            require(len(data) >= b["byteLength"] and len(data) - b["byteLength"] < 4,
                    "GLB BIN chunk size %d vs byteLength %d" % (len(data), b["byteLength"]))
            data = data[:b["byteLength"]]
        elif uri.startswith("data:"):
            head, _, payload = uri.partition(",")
            require(head == "data:application/octet-stream;base64", "bad data URI")
            data = base64.b64decode(payload, validate=True)
        else:
            data = (path.parent / uri).read_bytes()
        require(len(data) == b["byteLength"],
                "buffer %d: %d bytes, byteLength %d" % (i, len(data), b["byteLength"]))
        buffers.append(data)
    return doc, buffers


def read_accessor(doc, buffers, index):
    acc = doc["accessors"][index]
    view = doc["bufferViews"][acc["bufferView"]]
    data = buffers[view["buffer"]]
    voff = view.get("byteOffset", 0)
    require(voff % 4 == 0, "bufferView byteOffset %d not aligned to 4" % voff)
    require(voff + view["byteLength"] <= len(data), "bufferView exceeds its buffer")
    require("byteStride" not in view, "unexpected byteStride")
    ncomp = NUM_COMPONENTS[acc["type"]]
    csize = BYTE_SIZE[acc["componentType"]]
    aoff = acc.get("byteOffset", 0)
    require((voff + aoff) % 4 == 0, "accessor %d not aligned to 4" % index)
    nbytes = acc["count"] * ncomp * csize
    require(acc["count"] > 0, "accessor %d is empty" % index)
    require(aoff + nbytes <= view["byteLength"], "accessor %d exceeds its view" % index)
    fmt = {5120: "b", 5121: "B", 5122: "h", 5123: "H", 5125: "I", 5126: "f"}
    flat = struct.unpack_from("<%d%s" % (acc["count"] * ncomp, fmt[acc["componentType"]]),
                              data, voff + aoff)
    if ncomp == 1:
        return acc, list(flat)
    return acc, [tuple(flat[i:i + ncomp]) for i in range(0, len(flat), ncomp)]


def mat_mul(a, b):
    return [[sum(a[r][k] * b[k][c] for k in range(4)) for c in range(4)] for r in range(4)]


def node_matrix(node):
    if "matrix" in node:
        m = node["matrix"]
        require(len(m) == 16, "matrix needs 16 numbers")
        return [[m[c * 4 + r] for c in range(4)] for r in range(4)]
    t = node.get("translation", [0.0, 0.0, 0.0])
    x, y, z, w = node.get("rotation", [0.0, 0.0, 0.0, 1.0])
    require(abs(x * x + y * y + z * z + w * w - 1.0) < 1e-6, "rotation not unit")
    sx, sy, sz = node.get("scale", [1.0, 1.0, 1.0])
    r = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return [[r[0][0] * sx, r[0][1] * sy, r[0][2] * sz, t[0]],
            [r[1][0] * sx, r[1][1] * sy, r[1][2] * sz, t[1]],
            [r[2][0] * sx, r[2][1] * sy, r[2][2] * sz, t[2]],
            [0.0, 0.0, 0.0, 1.0]]


def transform_point(m, p):
    return tuple(m[r][0] * p[0] + m[r][1] * p[1] + m[r][2] * p[2] + m[r][3] for r in range(3))


def world_nodes(doc):
    """Yield (node index, world matrix) for every node of the default scene,
    checking that the node graph is a forest."""
    identity = [[1.0 if r == c else 0.0 for c in range(4)] for r in range(4)]
    seen = set()
    stack = [(n, identity) for n in reversed(doc["scenes"][doc.get("scene", 0)]["nodes"])]
    while stack:
        index, parent = stack.pop()
        require(index not in seen, "node %d reached twice" % index)
        seen.add(index)
        node = doc["nodes"][index]
        m = mat_mul(parent, node_matrix(node))
        yield index, m
        for child in reversed(node.get("children", [])):
            stack.append((child, m))
    require(seen == set(range(len(doc["nodes"]))), "some nodes are not in the scene")


def check_file(path, expect_camera, one_object_per_mesh=True):
    """Validate one scene file; return a dict of statistics.  With
    one_object_per_mesh (the small scenes) every mesh instance must be one
    closed convex solid or one planar surface and every light one planar
    triangle or quad; the large scenes group many solids per material and have
    curved lights, so only their triangles' winding is checked per face."""
    doc, buffers = load_gltf(path)
    require(doc["asset"]["version"] == "2.0", "asset.version must be 2.0")
    require(doc["asset"].get("generator") == GENERATOR, "unexpected generator")
    require(doc.get("scene") == 0 and len(doc.get("scenes", [])) >= 1, "scene/scenes")

    # Materials.
    emissive = set()
    for i, mat in enumerate(doc.get("materials", [])):
        pbr = mat["pbrMetallicRoughness"]
        require(len(pbr["baseColorFactor"]) == 4 and pbr["baseColorFactor"][3] == 1.0,
                "material %d baseColorFactor" % i)
        require(pbr["metallicFactor"] == 0.0 and pbr["roughnessFactor"] == 1.0,
                "material %d metallic/roughness" % i)
        e = mat.get("emissiveFactor", [0.0, 0.0, 0.0])
        if max(e) > 0.0:
            require(abs(max(e) - 1.0) < 1e-12, "material %d emissiveFactor not normalised" % i)
            strength = mat["extensions"][EMISSIVE_EXT]["emissiveStrength"]
            require(strength > 0.0, "material %d emissiveStrength" % i)
            require(EMISSIVE_EXT in doc.get("extensionsUsed", []), "extension not listed")
            require(pbr["baseColorFactor"][:3] == [0.0, 0.0, 0.0], "lights must be black")
            emissive.add(i)

    # Meshes: accessors, index ranges, min/max; gather local triangles.
    mesh_tris = []
    for mi, mesh in enumerate(doc["meshes"]):
        tris = []
        for prim in mesh["primitives"]:
            require(prim.get("mode", 4) == TRIANGLES and "mode" in prim,
                    "mesh %d: mode must be 4" % mi)
            acc, pos = read_accessor(doc, buffers, prim["attributes"]["POSITION"])
            require(acc["componentType"] == FLOAT and acc["type"] == "VEC3",
                    "mesh %d: POSITION must be float VEC3" % mi)
            require("min" in acc and "max" in acc, "mesh %d: POSITION min/max missing" % mi)
            for k in range(3):
                require(f32(acc["min"][k]) == min(p[k] for p in pos) and
                        f32(acc["max"][k]) == max(p[k] for p in pos),
                        "mesh %d: POSITION min/max do not match the data" % mi)
            if "indices" in prim:
                iacc, idx = read_accessor(doc, buffers, prim["indices"])
                require(iacc["componentType"] in (USHORT, UINT) and iacc["type"] == "SCALAR",
                        "mesh %d: bad index type" % mi)
                require(all(0 <= i < len(pos) for i in idx), "mesh %d: index out of range" % mi)
                require(set(idx) == set(range(len(pos))), "mesh %d: unused vertices" % mi)
            else:
                idx = list(range(len(pos)))
            require(len(idx) % 3 == 0, "mesh %d: not a triangle list" % mi)
            mat = prim.get("material")
            require(mat is not None, "mesh %d: no material" % mi)
            tris.extend(((pos[idx[i]], pos[idx[i + 1]], pos[idx[i + 2]]), mat)
                        for i in range(0, len(idx), 3))
        mesh_tris.append(tris)

    # World-space instances.
    instances, cameras = [], []
    for ni, m in world_nodes(doc):
        node = doc["nodes"][ni]
        if "mesh" in node:
            tris = [(tuple(transform_point(m, p) for p in t), mat)
                    for t, mat in mesh_tris[node["mesh"]]]
            instances.append((node.get("name", str(ni)), tris))
        if "camera" in node:
            cameras.append((doc["cameras"][node["camera"]], m))
    all_pts = [p for _, tris in instances for t, _ in tris for p in t]
    lo = [min(p[k] for p in all_pts) for k in range(3)]
    hi = [max(p[k] for p in all_pts) for k in range(3)]
    interior = tuple((lo[k] + hi[k]) / 2 for k in range(3))
    diag = length(sub(tuple(hi), tuple(lo)))

    n_lights = n_closed = 0
    for name, tris in instances:
        normals = []
        for t, _ in tris:
            n = cross(sub(t[1], t[0]), sub(t[2], t[0]))
            require(length(n) > 0.0, "%s: degenerate triangle" % name)
            normals.append(n)
        if not one_object_per_mesh:
            n_lights += any(mat in emissive for _, mat in tris)
            continue
        area = sum(length(n) for n in normals) / 2
        vector_area = mul((sum(n[0] for n in normals), sum(n[1] for n in normals),
                           sum(n[2] for n in normals)), 0.5)
        closed = length(vector_area) <= 1e-6 * area
        if closed:
            # Closed convex solid: its vertex centroid is behind every face,
            # and the signed volume is positive (outward normals).
            n_closed += 1
            verts = sorted({p for t, _ in tris for p in t})
            c = mean(verts)
            for (t, _), n in zip(tris, normals):
                require(dot(normalize(n), sub(c, t[0])) < -1e-12 * diag,
                        "%s: face not oriented outward (or solid not convex)" % name)
            vol = sum(dot(t[0], cross(t[1], t[2])) for t, _ in tris) / 6
            require(vol > 0.0, "%s: negative volume" % name)
        else:
            # Open planar surface (floor, wall, light): must face the interior.
            nu = normalize(vector_area)
            p0 = tris[0][0][0]
            for t, _ in tris:
                for p in t:
                    require(abs(dot(nu, sub(p, p0))) <= 1e-6 * diag,
                            "%s: neither a closed solid nor planar (a flipped face?)" % name)
            for (t, _), n in zip(tris, normals):
                require(dot(n, nu) > 0.0, "%s: inconsistent winding" % name)
                require(dot(n, sub(interior, t[0])) > 0.0,
                        "%s: faces away from the scene interior" % name)
        mats = {mat for _, mat in tris}
        if mats & emissive:
            require(mats <= emissive and not closed and len(tris) <= 2,
                    "%s: a light must be a planar triangle or quad" % name)
            n_lights += 1
    require(n_lights >= 1, "no emissive light")

    if expect_camera:
        require(len(cameras) == 1, "expected exactly one camera")
        cam, m = cameras[0]
        require(cam["type"] == "perspective", "camera must be perspective")
        persp = cam["perspective"]
        require(persp["yfov"] > 0 and persp["znear"] > 0 and persp["aspectRatio"] > 0,
                "bad perspective parameters")
        eye = (m[0][3], m[1][3], m[2][3])
        axes = [normalize((m[0][k], m[1][k], m[2][k])) for k in range(3)]
        rel = sub(interior, eye)
        xc, yc, zc = dot(rel, axes[0]), dot(rel, axes[1]), dot(rel, axes[2])
        t = math.tan(persp["yfov"] / 2)
        require(zc < 0 and abs(yc / zc) < t and abs(xc / zc) < t * persp["aspectRatio"],
                "the scene centre is not in the camera's view")
    else:
        require(not cameras, "hard/ scenes must not have a camera")

    if path.stem == "skew_bars":
        check_skew_bars(instances)

    return {"nodes": len(doc["nodes"]), "meshes": len(doc["meshes"]),
            "triangles": sum(len(t) for _, t in instances), "lights": n_lights,
            "closed": n_closed, "open": len(instances) - n_closed}


def check_skew_bars(instances):
    """No two bars (nor a bar and the axis-aligned floor/light) have
    parallel edges."""
    dirs = {}
    for name, tris in instances:
        ds = []
        for t, _ in tris:
            for i in range(3):
                d = normalize(sub(t[(i + 1) % 3], t[i]))
                ds.append(d)
        dirs[name] = ds
    names = [n for n in dirs if n.startswith("bar")]
    require(len(names) == 6, "skew_bars needs 6 bars")
    for i, a in enumerate(names):
        for b in names[i + 1:] + ["floor", "light"]:
            for u in dirs[a]:
                for v in dirs[b]:
                    require(length(cross(u, v)) > math.sin(math.radians(0.5)),
                            "skew_bars: %s and %s have parallel edges" % (a, b))


# ---------------------------------------------------------------------------

def main(argv=None):
    default_out = Path(__file__).resolve().parent.parent / "scenes"
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=default_out,
                    help="output directory (default: %(default)s)")
    ap.add_argument("--check-only", action="store_true",
                    help="do not write anything, only check existing files")
    ap.add_argument("--large", action="store_true",
                    help="write and check only the large scenes (not committed; tools/setup.sh runs this)")
    args = ap.parse_args(argv)
    out = args.out
    scenes = LARGE_SCENES if args.large else SCENES

    stats = {}
    if not args.check_only:
        for rel, builder, fmt in scenes:
            path = out / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            scene = builder()
            if fmt == "glb":
                files = write_glb(scene, path)
            else:
                files = write_gltf(scene, path, external_bin=(fmt == "gltf+bin"))
            stats[rel] = (scene.faces, scene.triangles, files)
        if not args.large:
            write_readme(out)

    failures = 0
    print("%-40s %9s %6s %6s %7s" % ("scene", "bytes", "faces", "tris", "check"))
    for rel, builder, fmt in scenes:
        path = out / rel
        try:
            info = check_file(path, expect_camera=not rel.startswith(("hard/", "open/")), one_object_per_mesh=not args.large)
            status = "ok"
        except (CheckError, OSError, KeyError, ValueError, struct.error) as e:
            info, status = None, "FAIL: %s" % e
            failures += 1
        size = path.stat().st_size if path.exists() else 0
        if fmt == "gltf+bin" and path.with_suffix(".bin").exists():
            size += path.with_suffix(".bin").stat().st_size
        faces = stats[rel][0] if rel in stats else "-"
        tris = info["triangles"] if info else "-"
        print("%-40s %9d %6s %6s  %s" % (rel, size, faces, tris, status))
    if failures:
        print("%d scene(s) failed the check" % failures, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
