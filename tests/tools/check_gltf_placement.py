#!/usr/bin/python3
"""Checks the instance transforms of a glTF scene made by make_gltf_scene.py
against the same meshes placed by hand: writes OUT.obj, the OBJ files'
triangles moved by each node's world matrix (translation x rotation x scale,
times its parents'), computed here with numpy, independently of the reader.
Convert both and compare them with lsvdag-diff (docs/renders.md).

    check_gltf_placement.py OUT.obj MESH.obj:SPEC[;SPEC...] [MESH.obj:...]

with the arguments given to make_gltf_scene.py after its output.
"""
import os
import sys

import numpy as np

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_gltf_scene import node_of, read_obj  # noqa: E402


def local_matrix(node):
    m = np.eye(4)
    x, y, z, w = node.get('rotation', [0.0, 0.0, 0.0, 1.0])
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m[:3, :3] = r @ np.diag(node.get('scale', [1.0, 1.0, 1.0]))
    m[:3, 3] = node.get('translation', [0.0, 0.0, 0.0])
    return m


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    nodes, placed = [], []  # every node as (matrix, parent), and (node, mesh) to draw
    meshes = []
    for arg in sys.argv[2:]:
        path, _, transforms = arg.partition(':')
        verts, tris = read_obj(path)
        # glTF stores positions as float32: the reader sees these values.
        meshes.append((np.array(verts, dtype=np.float32).astype(np.float64), tris))
        for spec in (transforms.split(';') if transforms else ['']):
            node, parent = node_of(spec)
            nodes.append((local_matrix(node), parent))
            placed.append((len(nodes) - 1, len(meshes) - 1))
    with open(sys.argv[1], 'w') as out:
        base = 1
        for index, mesh in placed:
            world, i = np.eye(4), index
            while i is not None:
                world = nodes[i][0] @ world
                i = nodes[i][1]
            verts, tris = meshes[mesh]
            moved = verts @ world[:3, :3].T + world[:3, 3]
            out.writelines(f"v {x!r} {y!r} {z!r}\n" for x, y, z in moved.tolist())
            out.writelines(f"f {a + base} {b + base} {c + base}\n" for a, b, c in tris)
            base += len(verts)


if __name__ == '__main__':
    main()
