#!/usr/bin/env python3
"""Writes the small test models of crates/birsm/tests/data (a few KB each, standard library only).

    python3 tools/testdata/make_models.py

textured-quad.gltf   a 2 x 2 m quad at z = 0 facing +z, external .bin and a quadrant PNG
                     (red | green over blue | white), a camera and a sun (KHR_lights_punctual)
hierarchy.glb        one cube mesh instanced by nested nodes: parent (translate, scale) ->
                     child (rotate), and a mirrored child (scale -1), plus a floor; no textures
spot.gltf            a floor lit by a KHR spot light straight down, with a camera; data URIs only
lamps.gltf           spot.gltf's floor lit by two KHR lights: a point light 2 m above (-1, 0, 0)
                     and spot.gltf's spot above (1, 0, 0)
cutout.gltf          textured-quad's quad with alpha MASK: the texture's left half is transparent
box.obj (+ .mtl)     an OBJ quad with a map_Kd texture (quadrants.png), v up the image
"""
import base64, json, math, os, struct, zlib

OUT = os.path.join(os.path.dirname(__file__), "..", "..", "crates", "birsm", "tests", "data")


def png(width, height, pixel):
    rows = b"".join(b"\0" + b"".join(bytes(pixel(x, y)) for x in range(width)) for y in range(height))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")


def quadrants(x, y, alpha_left=255):
    # 8 x 8: top-left red, top-right green, bottom-left blue, bottom-right white.
    left, top = x < 4, y < 4
    rgb = (255, 0, 0) if left and top else (0, 255, 0) if top else (0, 0, 255) if left else (255, 255, 255)
    return rgb + ((alpha_left if left else 255),)


class Buffer:
    def __init__(self):
        self.data, self.views, self.accessors = b"", [], []

    def add(self, fmt, values, kind, component, count, target=None, minmax=None):
        while len(self.data) % 4:
            self.data += b"\0"
        raw = struct.pack("<" + fmt * (len(values)), *values)
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(raw)}
        if target:
            view["target"] = target
        self.views.append(view)
        self.data += raw
        acc = {"bufferView": len(self.views) - 1, "componentType": component, "count": count, "type": kind}
        if minmax:
            acc["min"], acc["max"] = minmax
        self.accessors.append(acc)
        return len(self.accessors) - 1


def mesh_accessors(buf, positions, normals, uvs, indices):
    flat = [c for p in positions for c in p]
    lo = [min(p[i] for p in positions) for i in range(3)]
    hi = [max(p[i] for p in positions) for i in range(3)]
    attrs = {"POSITION": buf.add("f", flat, "VEC3", 5126, len(positions), 34962, (lo, hi))}
    if normals:
        attrs["NORMAL"] = buf.add("f", [c for n in normals for c in n], "VEC3", 5126, len(normals), 34962)
    if uvs:
        attrs["TEXCOORD_0"] = buf.add("f", [c for t in uvs for c in t], "VEC2", 5126, len(uvs), 34962)
    return attrs, buf.add("I", indices, "SCALAR", 5125, len(indices), 34963)


QUAD_P = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
QUAD_N = [(0, 0, 1)] * 4
QUAD_UV = [(0, 1), (1, 1), (1, 0), (0, 0)]  # glTF: v = 0 at the image's top
QUAD_I = [0, 1, 2, 0, 2, 3]


def camera_node(z):
    return {"name": "camera", "camera": 0, "translation": [0, 0, z]}


def write_gltf(name, doc, buf, uri=None):
    if uri:
        doc["buffers"] = [{"uri": uri, "byteLength": len(buf.data)}]
        with open(os.path.join(OUT, uri), "wb") as f:
            f.write(buf.data)
    else:
        doc["buffers"] = [{"uri": "data:application/octet-stream;base64," + base64.b64encode(buf.data).decode(),
                           "byteLength": len(buf.data)}]
    doc["bufferViews"], doc["accessors"] = buf.views, buf.accessors
    doc["asset"] = {"version": "2.0", "generator": "birsm tools/testdata/make_models.py"}
    with open(os.path.join(OUT, name), "w") as f:
        json.dump(doc, f, indent=1)


def textured_quad(name, cutout):
    buf = Buffer()
    attrs, idx = mesh_accessors(buf, QUAD_P, QUAD_N, QUAD_UV, QUAD_I)
    material = {"name": "quadrants", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                               "baseColorFactor": [0.9, 0.9, 0.9, 1.0]}}
    if cutout:
        material["alphaMode"], material["alphaCutoff"] = "MASK", 0.5
    image = "quadrants-alpha.png" if cutout else "quadrants.png"
    with open(os.path.join(OUT, image), "wb") as f:
        f.write(png(8, 8, lambda x, y: quadrants(x, y, 0 if cutout else 255)))
    doc = {
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "directional", "intensity": 3.0}]}},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [{"name": "quad", "mesh": 0}, camera_node(3.0),
                  {"name": "sun", "extensions": {"KHR_lights_punctual": {"light": 0}}}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.9, "aspectRatio": 1.0, "znear": 0.1}}],
        "meshes": [{"name": "quad", "primitives": [{"attributes": attrs, "indices": idx, "material": 0}]}],
        "materials": [material],
        "textures": [{"source": 0}],
        "images": [{"uri": image}],
    }
    write_gltf(name, doc, buf, uri=name.replace(".gltf", ".bin"))


def cube():
    p, n, i = [], [], []
    for axis in range(3):
        for s in (-1, 1):
            normal = [0, 0, 0]
            normal[axis] = s
            u, v = [(axis + 1) % 3, (axis + 2) % 3]
            base = len(p)
            for a, b in [(-1, -1), (1, -1), (1, 1), (-1, 1)]:
                c = [0.0, 0.0, 0.0]
                c[axis], c[u], c[v] = 0.5 * s, 0.5 * a, 0.5 * b
                p.append(tuple(c))
                n.append(tuple(normal))
            i += [base, base + 1, base + 2, base, base + 2, base + 3] if s > 0 else [base, base + 2, base + 1, base, base + 3, base + 2]
    return p, n, i


def hierarchy():
    buf = Buffer()
    p, n, i = cube()
    cube_attrs, cube_idx = mesh_accessors(buf, p, n, None, i)
    floor = [(-6, 0, -6), (6, 0, -6), (6, 0, 6), (-6, 0, 6)]
    floor_attrs, floor_idx = mesh_accessors(buf, floor, [(0, 1, 0)] * 4, None, [0, 2, 1, 0, 3, 2])
    s = math.sqrt(0.5)
    doc = {
        "scene": 0,
        "scenes": [{"nodes": [0, 3]}],
        "nodes": [
            {"name": "parent", "translation": [2, 1, 0], "scale": [2, 2, 2], "children": [1, 2]},
            # 45 degrees about y: the unit cube's corners reach 0.707 along x and z.
            {"name": "rotated", "rotation": [0, math.sin(math.pi / 8), 0, math.cos(math.pi / 8)], "mesh": 0},
            {"name": "mirrored", "translation": [-2, 0, 0], "scale": [-1, 1, 1], "mesh": 1},
            {"name": "floor", "mesh": 2},
        ],
        "meshes": [
            {"name": "red cube", "primitives": [{"attributes": cube_attrs, "indices": cube_idx, "material": 0}]},
            {"name": "blue cube", "primitives": [{"attributes": cube_attrs, "indices": cube_idx, "material": 1}]},
            {"name": "floor", "primitives": [{"attributes": floor_attrs, "indices": floor_idx, "material": 2}]},
        ],
        "materials": [
            {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.1, 0.1, 1]}},
            {"name": "blue", "pbrMetallicRoughness": {"baseColorFactor": [0.1, 0.1, 0.8, 1]}},
            {"name": "grey", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1]}},
        ],
    }
    doc["bufferViews"], doc["accessors"] = buf.views, buf.accessors
    doc["buffers"] = [{"byteLength": len(buf.data)}]
    doc["asset"] = {"version": "2.0", "generator": "birsm tools/testdata/make_models.py"}
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    bin_ = buf.data + b"\0" * (-len(buf.data) % 4)
    glb = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(js) + 8 + len(bin_))
    glb += struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_), 0x004E4942) + bin_
    _ = s
    with open(os.path.join(OUT, "hierarchy.glb"), "wb") as f:
        f.write(glb)


# -90 degrees about x: a node's -z axis (a light's or camera's view) points down.
DOWN = [-math.sqrt(0.5), 0, 0, math.sqrt(0.5)]
SPOT = {"type": "spot", "intensity": 20.0, "color": [1, 0.9, 0.8],
        "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.35}}


def lit_floor(name, lights, light_nodes):
    """A grey 8 x 8 m floor seen straight down from 6 m, lit by `lights` placed by `light_nodes`."""
    buf = Buffer()
    floor = [(-4, 0, -4), (4, 0, -4), (4, 0, 4), (-4, 0, 4)]
    attrs, idx = mesh_accessors(buf, floor, [(0, 1, 0)] * 4, None, [0, 2, 1, 0, 3, 2])
    nodes = [{"name": "floor", "mesh": 0}] + light_nodes + [
        {"name": "camera", "camera": 0, "translation": [0, 6, 0], "rotation": DOWN}]
    doc = {
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": lights}},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "cameras": [{"type": "perspective", "perspective": {"yfov": 1.2, "aspectRatio": 1.0, "znear": 0.1}}],
        "meshes": [{"name": "floor", "primitives": [{"attributes": attrs, "indices": idx, "material": 0}]}],
        "materials": [{"name": "grey", "pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.6, 0.6, 1]}}],
    }
    write_gltf(name, doc, buf)


def spot():
    # The spot points down from above (1, 0, 0).
    lit_floor("spot.gltf", [SPOT], [
        {"name": "spot", "translation": [1, 3, 0], "rotation": DOWN,
         "extensions": {"KHR_lights_punctual": {"light": 0}}}])


def lamps():
    point = {"type": "point", "intensity": 8.0, "color": [1, 0.8, 0.6], "range": 5.0}
    lit_floor("lamps.gltf", [point, SPOT], [
        {"name": "lamp", "translation": [-1, 2, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "spot", "translation": [1, 3, 0], "rotation": DOWN,
         "extensions": {"KHR_lights_punctual": {"light": 1}}}])


def obj():
    with open(os.path.join(OUT, "box.mtl"), "w") as f:
        f.write("newmtl quadrants\nKd 0.9 0.9 0.9\nmap_Kd quadrants.png\n")
    with open(os.path.join(OUT, "box.obj"), "w") as f:
        f.write("# a textured quad facing +z (birsm tools/testdata/make_models.py)\nmtllib box.mtl\no quad\n")
        for p in QUAD_P:
            f.write("v %g %g %g\n" % p)
        for u, v in [(0, 0), (1, 0), (1, 1), (0, 1)]:  # OBJ: v = 0 at the image's bottom
            f.write("vt %g %g\n" % (u, v))
        f.write("usemtl quadrants\nf 1/1 2/2 3/3 4/4\n")


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    textured_quad("textured-quad.gltf", cutout=False)
    textured_quad("cutout.gltf", cutout=True)
    hierarchy()
    spot()
    lamps()
    obj()
    for name in sorted(os.listdir(OUT)):
        print(name, os.path.getsize(os.path.join(OUT, name)), "bytes")
