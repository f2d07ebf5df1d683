#!/usr/bin/env python3
"""offset_hand_mesh.py IN.glb OUT.glb PHALANX_MM PALM_MM

A copy of a skinned hand .glb (the WebXR hand's layout: one mesh, one skin, float POSITION
and NORMAL, byte JOINTS_0) with every vertex moved along its normal: PHALANX_MM when its
strongest skin joint is a phalanx or tip joint (thumb proximal/distal, finger proximal/
intermediate/distal), PALM_MM otherwise. The skeleton is unchanged, so `gausshand synth
--mesh OUT.glb` renders another surface on the same ground truth (docs/model_fitting.md,
"Other surfaces")."""
import json, struct, sys
src, dst, finger_mm, palm_mm = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
b = open(src, 'rb').read()
jl, _ = struct.unpack_from('<II', b, 12)
j = json.loads(b[20:20 + jl])
bl, _ = struct.unpack_from('<II', b, 20 + jl)
binoff = 28 + jl
bin_ = bytearray(b[binoff:binoff + bl])
prim = j['meshes'][0]['primitives'][0]
A = prim['attributes']
def view(acc):
    a = j['accessors'][acc]; v = j['bufferViews'][a['bufferView']]
    return a, v['byteOffset'] + a.get('byteOffset', 0)
pa, po = view(A['POSITION']); na, no = view(A['NORMAL'])
ja, jo = view(A['JOINTS_0']); wa, wo = view(A['WEIGHTS_0'])
skin = j['skins'][0]['joints']
names = [j['nodes'][k]['name'] for k in skin]
n = pa['count']
assert ja['componentType'] == 5121
lo = [1e9] * 3; hi = [-1e9] * 3
for i in range(n):
    p = list(struct.unpack_from('<3f', bin_, po + 12 * i))
    q = struct.unpack_from('<3f', bin_, no + 12 * i)
    js = struct.unpack_from('<4B', bin_, jo + 4 * i)
    ws = struct.unpack_from('<4f', bin_, wo + 16 * i)
    name = names[js[max(range(4), key=lambda k: ws[k])]]
    finger = 'phalanx' in name or name.endswith('tip')
    d = (finger_mm if finger else palm_mm) * 1e-3
    p = [p[k] + d * q[k] for k in range(3)]
    struct.pack_into('<3f', bin_, po + 12 * i, *p)
    lo = [min(lo[k], p[k]) for k in range(3)]; hi = [max(hi[k], p[k]) for k in range(3)]
pa['min'] = lo; pa['max'] = hi
js_ = json.dumps(j, separators=(',', ':')).encode()
js_ += b' ' * ((4 - len(js_) % 4) % 4)
out = struct.pack('<III', 0x46546C67, 2, 12 + 8 + len(js_) + 8 + len(bin_))
out += struct.pack('<II', len(js_), 0x4E4F534A) + js_ + struct.pack('<II', len(bin_), 0x004E4942) + bytes(bin_)
open(dst, 'wb').write(out)
print(dst, n, 'vertices moved', finger_mm, palm_mm)
