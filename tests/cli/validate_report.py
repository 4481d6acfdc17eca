# `hdgltf validate --json` read back by a reader of the official glTF-Validator report shape
# (written here from that shape: uri, mimeType, validatorVersion, issues {numErrors,
# numWarnings, numInfos, numHints, messages [{code, message, severity, pointer}],
# truncated}): every report parses, its counts match its messages, severities are the
# official integers, every pointer resolves in the asset, and the report rebuilt from the
# parsed form equals the one written (besides hdgltf's documented `valid`).
# Usage: validate_report.py HDGLTF_CLI
import base64
import json
import os
import struct
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field

SEVERITIES = {0: "Error", 1: "Warning", 2: "Information", 3: "Hint"}


@dataclass
class Message:
    code: str
    message: str
    severity: int
    pointer: str = ""

    @staticmethod
    def read(d):
        assert set(d) <= {"code", "message", "severity", "pointer", "offset"}, d
        assert isinstance(d["code"], str) and d["code"].isupper(), d
        assert isinstance(d["message"], str) and d["message"], d
        assert d["severity"] in SEVERITIES, d
        return Message(d["code"], d["message"], d["severity"], d.get("pointer", ""))

    def write(self):
        return {"code": self.code, "message": self.message, "pointer": self.pointer, "severity": self.severity}


@dataclass
class Report:
    uri: str
    mimeType: str
    validatorVersion: str
    numbers: dict
    truncated: bool
    messages: list = field(default_factory=list)
    extensions: dict = field(default_factory=dict)

    @staticmethod
    def read(d):
        issues = d["issues"]
        numbers = {k: issues[k] for k in ("numErrors", "numWarnings", "numInfos", "numHints")}
        assert all(isinstance(v, int) and v >= 0 for v in numbers.values()), numbers
        assert d["mimeType"] in ("model/gltf+json", "model/gltf-binary"), d["mimeType"]
        extra = {k: v for k, v in d.items() if k not in ("uri", "mimeType", "validatorVersion", "issues", "info", "validatedAt")}
        return Report(d["uri"], d["mimeType"], d["validatorVersion"], numbers, issues["truncated"],
                      [Message.read(m) for m in issues["messages"]], extra)

    def write(self):
        issues = dict(self.numbers, messages=[m.write() for m in self.messages], truncated=self.truncated)
        return dict({"uri": self.uri, "mimeType": self.mimeType, "validatorVersion": self.validatorVersion, "issues": issues},
                    **self.extensions)


def resolve(doc, pointer):
    node = doc
    for token in pointer.split("/")[1:]:
        token = token.replace("~1", "/").replace("~0", "~")
        node = node[int(token)] if isinstance(node, list) else node[token]
    return node


cli = sys.argv[1]
work = tempfile.mkdtemp()
positions = base64.b64encode(struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)).decode()
valid = {
    "asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
    "bufferViews": [{"buffer": 0, "byteLength": 36, "target": 34962}],
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64," + positions}],
}
invalid = json.loads(json.dumps(valid))
invalid["nodes"][0]["mesh"] = 4                      # UNRESOLVED_REFERENCE
invalid["accessors"][0]["max"] = [1, 2, 0]           # ACCESSOR_MAX_MISMATCH
invalid["materials"] = [{"alphaMode": "SOMETIMES"}]  # VALUE_NOT_IN_LIST (a warning)
invalid["meshes"][0]["primitives"][0]["mode"] = 9    # VALUE_NOT_IN_LIST
files = {}
for name, doc in (("valid.gltf", valid), ("invalid.gltf", invalid)):
    files[name] = doc
    with open(os.path.join(work, name), "w") as f:
        json.dump(doc, f)
text = json.dumps(valid).encode()
text += b" " * (-len(text) % 4)
glb = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(text) + 64) + struct.pack("<II", len(text), 0x4E4F534A) + text
with open(os.path.join(work, "cut.glb"), "wb") as f:
    f.write(glb)  # its header promises 64 more bytes than the file holds

paths = [os.path.join(work, n) for n in ("valid.gltf", "invalid.gltf", "cut.glb")]
out = subprocess.run([cli, "validate", "--json", "--max-severity", "hint"] + paths, capture_output=True, text=True)
assert out.returncode == 1, (out.returncode, out.stderr)  # one invalid file at least
batch = json.loads(out.stdout)
assert batch["files"] == 3 and batch["invalid"] == 2, {k: batch[k] for k in ("files", "invalid")}
codes = {}
for written in batch["results"]:
    report = Report.read(written)
    assert report.write() == written, "the report does not round-trip:\n%s\n%s" % (report.write(), written)
    counted = {"numErrors": 0, "numWarnings": 0, "numInfos": 0, "numHints": 0}
    for m in report.messages:
        counted[("numErrors", "numWarnings", "numInfos", "numHints")[m.severity]] += 1
    assert counted == report.numbers, (report.uri, counted, report.numbers)
    assert report.extensions.get("valid") == (report.numbers["numErrors"] == 0), report.uri
    name = os.path.basename(report.uri)
    codes[name] = {m.code for m in report.messages}
    if name in files:
        for m in report.messages:
            if m.pointer:
                resolve(files[name], m.pointer)  # raises when the pointer names nothing
# The single-file form is the report itself.
single = json.loads(subprocess.run([cli, "validate", "--json", paths[1]], capture_output=True, text=True).stdout)
assert Report.read(single).write() == single
expected = {"valid.gltf": set(), "invalid.gltf": {"UNRESOLVED_REFERENCE", "ACCESSOR_MAX_MISMATCH", "VALUE_NOT_IN_LIST"},
            "cut.glb": {"GLB_LENGTH_MISMATCH"}}
for name, want in expected.items():
    assert want <= codes[name] and (want or not codes[name]), (name, codes[name])
print("3 reports read back in the official shape:", {n: sorted(c) for n, c in codes.items()})
