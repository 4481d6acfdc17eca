# The Python module on a hierarchy 10^5 levels deep: loads, renders, converts and edits
# without recursion; lists of path strings that would not fit are refused with an error.
import os
import sys
import tempfile

import hdgltf

work = tempfile.mkdtemp()
chain = os.path.join(work, "chain.gltf")
hdgltf.write_test_scene("chain", chain, nodes=100000)
scene = hdgltf.Scene(chain)
image = scene.render(64, 64)
assert image.shape == (64, 64, 4), image.shape
assert image[..., 3].max() > 0.5, "the chain is drawn"
warnings = scene.convert(os.path.join(work, "chain.usda"))
with open(os.path.join(work, "chain.usda")) as f:
    xforms = sum(1 for line in f if 'def Xform "n' in line)
assert xforms == 100000, xforms
scene.set_transform("n50000", [[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
scene.render(32, 32)
try:
    scene.prims()
except ValueError as e:
    assert "MiB of text" in str(e), e
else:
    sys.exit("prims() of a 10^5-deep chain should be refused")
# A shallow scene of the same size lists its prims.
flat = os.path.join(work, "flat.gltf")
hdgltf.write_test_scene("flat", flat, nodes=100000)
assert len(hdgltf.Scene(flat).prims()) == 100000
print("deep hierarchy: ok")
