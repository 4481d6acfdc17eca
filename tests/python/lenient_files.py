# Files the glTF 2.0 specification allows, each written here from the specification's text:
# every one must pass `hdgltf validate` (no error), `hdgltf render`, `hdgltf convert` and the
# Python module (load, render, convert). Usage: lenient_files.py HDGLTF_CLI
import base64
import json
import os
import struct
import subprocess
import sys
import tempfile

import hdgltf

cli = sys.argv[1]
work = tempfile.mkdtemp()
POSITIONS = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)


def triangle(uri=None):
    """One triangle; its positions in buffer 0 (a data URI unless `uri` is given)."""
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36, "uri": uri or "data:application/octet-stream;base64," + base64.b64encode(POSITIONS).decode()}],
    }


def glb(doc, bin_chunk, tail=b""):
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    bin_chunk += b"\0" * (-len(bin_chunk) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(bin_chunk), 0x004E4942) + bin_chunk
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body + tail


cases = {}
# 3.6.1.1: a buffer's data may be a data URI of either MIME type.
cases["gltf_buffer_mime.gltf"] = triangle("data:application/gltf-buffer;base64," + base64.b64encode(POSITIONS).decode())
# 5.10: uri is not required; in a .gltf a buffer without one has no data (unused here).
doc = triangle()
doc["buffers"].append({"byteLength": 64})
cases["buffer_without_uri.gltf"] = doc
# JSON Schema counts 3.0 as an integer: integer properties written as floats.
doc = triangle()
doc["scene"] = 0.0
doc["scenes"][0]["nodes"] = [0.0]
doc["nodes"][0]["mesh"] = 0.0
doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 0.0
doc["meshes"][0]["primitives"][0]["mode"] = 4.0
doc["accessors"][0].update({"bufferView": 0.0, "componentType": 5126.0, "count": 3.0})
doc["bufferViews"][0].update({"buffer": 0.0, "byteLength": 36.0, "byteOffset": 0.0})
doc["buffers"][0]["byteLength"] = 36.0
cases["integers_as_floats.gltf"] = doc
# Names, extras of any JSON type, custom properties outside extensions, and objects nothing
# uses are all allowed (a validator may note them; a loader ignores them).
doc = triangle()
doc["asset"].update({"generator": "hdgltf lenient test", "copyright": "none", "extras": [1, "two"]})
doc["nodes"][0].update({"name": "tri", "extras": 3.5, "customProperty": {"a": 1}})
doc["nodes"].append({"name": "unused node"})
doc["meshes"][0]["name"] = "mesh"
doc["materials"] = [{"name": "unused material", "extras": "text"}]
doc["samplers"] = [{"name": "unused sampler"}]
doc["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}, "name": "unused camera"}]
doc["accessors"].append({"componentType": 5126, "count": 2, "type": "SCALAR", "name": "all zeros (no bufferView)"})
doc["scenes"].append({"name": "empty scene"})
cases["names_extras_unused.gltf"] = doc
# 4.4.3.1: the container ends at its length; bytes after it are not part of the asset.
doc = triangle()
del doc["buffers"][0]["uri"]
cases["trailing_bytes.glb"] = glb(doc, POSITIONS, tail=b"\0\0\0\0xyz")

failures = []
for name, content in cases.items():
    path = os.path.join(work, name)
    with open(path, "wb") as f:
        f.write(content if isinstance(content, bytes) else json.dumps(content).encode())
    for args in (["validate", path], ["render", path, "-o", path + ".png", "--width", "16", "--height", "16", "-q"],
                 ["convert", path, path + ".usda"]):
        r = subprocess.run([cli] + args, capture_output=True, text=True)
        if r.returncode != 0:
            failures.append(f"{name}: hdgltf {args[0]} exited {r.returncode}: {(r.stdout + r.stderr).strip()[:300]}")
    try:
        scene = hdgltf.Scene(path)
        assert len(scene.prims()) == 1, scene.prims()
        scene.render_to_file(path + ".py.png", 16, 16)
        scene.convert(path + ".py.usda")
    except Exception as e:  # noqa: BLE001 - every failure is reported
        failures.append(f"{name}: Python: {e}")
for f in failures:
    print(f)
print(f"{len(cases)} allowed files, {len(failures)} refusals")
sys.exit(1 if failures else 0)
