#!/usr/bin/env python3
"""side_view_poses.py IN.jsonl OUT.jsonl FRAME ANGLE_DEG

One record of a poses.jsonl (or groundtruth.jsonl) with its global rotation turned by ANGLE
degrees about the camera's y axis through the wrist, and without joint_rotations, so that
`gausshand export-gltf OUT.jsonl --model MODEL --preview PNG` recomputes the joints from the
DOFs with MODEL and draws the hand from the side (docs/model_fitting.md, the curl prior).
"""
import json, math, sys
src, dst, frame, ang = sys.argv[1], sys.argv[2], int(sys.argv[3]), math.radians(float(sys.argv[4]))
def rodrigues(v):
    th = math.sqrt(sum(x * x for x in v))
    if th < 1e-12: return [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    k = [x / th for x in v]; c, s = math.cos(th), math.sin(th)
    K = [[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]]
    return [[(i == j) + s * K[i][j] + (1 - c) * sum(K[i][m] * K[m][j] for m in range(3)) for j in range(3)] for i in range(3)]
def log(R):
    c = max(-1.0, min(1.0, (R[0][0] + R[1][1] + R[2][2] - 1) / 2)); th = math.acos(c)
    if th < 1e-9: return [0.0, 0.0, 0.0]
    s = 2 * math.sin(th)
    return [th * (R[2][1] - R[1][2]) / s, th * (R[0][2] - R[2][0]) / s, th * (R[1][0] - R[0][1]) / s]
mul = lambda A, B: [[sum(A[i][m] * B[m][j] for m in range(3)) for j in range(3)] for i in range(3)]
Ry = [[math.cos(ang), 0, math.sin(ang)], [0, 1, 0], [-math.sin(ang), 0, math.cos(ang)]]
for line in open(src):
    r = json.loads(line)
    if r['frame'] != frame: continue
    h = r['hands'][0]
    d = h['dofs']; d[3:6] = log(mul(Ry, rodrigues(d[3:6])))
    out = {'frame': 0, 'time_s': 0.0, 'hands': [{'id': 0, 'handedness': h.get('handedness', 'right'), 'dofs': d, 'joints': h['joints']}]}
    open(dst, 'w').write(json.dumps(out) + '\n')
    break
