#!/usr/bin/env python3
"""Writes a glTF 2.0 scene (.glb) that places OBJ meshes several times.

    make_gltf_scene.py OUT.glb MESH.obj[:TRANSFORMS] ...

Each OBJ becomes one glTF mesh (positions as floats, uint32 indices; polygons
triangulated as fans) and each of its transforms one node using that mesh.
TRANSFORMS is a ';'-separated list of node transforms, each a ','-separated
list of t=x/y/z (translation), r=axis/degrees (rotation about x, y or z),
s=k or s=x/y/z (scale), and p=N (the node is a child of the N-th node made so
far, 0-based; its transform is then relative to that node's). Without
TRANSFORMS the mesh is placed once, untransformed.

Example (docs/renders.md):
    make_gltf_scene.py bunnies.glb \
        'bunny.obj:t=0/0/0;t=0.2/0/0,r=y/90;t=-0.2/0/0,s=0.6;p=2,t=0/0.15/0,r=z/30'
"""
import json
import math
import struct
import sys


def read_obj(path):
    verts, tris = [], []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == 'v':
                verts.append(tuple(float(x) for x in parts[1:4]))
            elif parts[0] == 'f':
                ids = []
                for p in parts[1:]:
                    i = int(p.split('/')[0])
                    ids.append(i - 1 if i > 0 else len(verts) + i)
                for k in range(1, len(ids) - 1):
                    tris.append((ids[0], ids[k], ids[k + 1]))
    return verts, tris


def node_of(spec):
    node, parent = {}, None
    for item in filter(None, spec.split(',')):
        key, value = item.split('=', 1)
        if key == 't':
            node['translation'] = [float(x) for x in value.split('/')]
        elif key == 'r':
            axis, degrees = value.split('/')
            half = math.radians(float(degrees)) / 2
            q = [0.0, 0.0, 0.0, math.cos(half)]
            q['xyz'.index(axis)] = math.sin(half)
            node['rotation'] = q
        elif key == 's':
            s = [float(x) for x in value.split('/')]
            node['scale'] = s * 3 if len(s) == 1 else s
        elif key == 'p':
            parent = int(value)
        else:
            raise SystemExit('unknown transform key ' + key)
    return node, parent


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    out = sys.argv[1]
    doc = {'asset': {'version': '2.0', 'generator': 'lsvdag make_gltf_scene.py'},
           'scene': 0, 'scenes': [{'nodes': []}], 'nodes': [], 'meshes': [],
           'accessors': [], 'bufferViews': []}
    bin_ = bytearray()
    for arg in sys.argv[2:]:
        path, _, transforms = arg.partition(':')
        verts, tris = read_obj(path)
        views = []
        for data, target in ((struct.pack('<%df' % (3 * len(verts)), *[c for v in verts for c in v]), 34962),
                             (struct.pack('<%dI' % (3 * len(tris)), *[i for t in tris for i in t]), 34963)):
            while len(bin_) % 4:
                bin_.append(0)
            doc['bufferViews'].append({'buffer': 0, 'byteOffset': len(bin_),
                                       'byteLength': len(data), 'target': target})
            views.append(len(doc['bufferViews']) - 1)
            bin_ += data
        lo = [min(v[k] for v in verts) for k in range(3)]
        hi = [max(v[k] for v in verts) for k in range(3)]
        doc['accessors'].append({'bufferView': views[0], 'componentType': 5126,
                                 'count': len(verts), 'type': 'VEC3', 'min': lo, 'max': hi})
        doc['accessors'].append({'bufferView': views[1], 'componentType': 5125,
                                 'count': 3 * len(tris), 'type': 'SCALAR'})
        doc['meshes'].append({'name': path.rsplit('/', 1)[-1],
                              'primitives': [{'attributes': {'POSITION': len(doc['accessors']) - 2},
                                              'indices': len(doc['accessors']) - 1}]})
        mesh = len(doc['meshes']) - 1
        for spec in (transforms.split(';') if transforms else ['']):
            node, parent = node_of(spec)
            node['mesh'] = mesh
            doc['nodes'].append(node)
            index = len(doc['nodes']) - 1
            if parent is None:
                doc['scenes'][0]['nodes'].append(index)
            else:
                doc['nodes'][parent].setdefault('children', []).append(index)
    doc['buffers'] = [{'byteLength': len(bin_)}]
    text = json.dumps(doc, separators=(',', ':')).encode()
    text += b' ' * (-len(text) % 4)
    bin_ += b'\0' * (-len(bin_) % 4)
    with open(out, 'wb') as f:
        f.write(struct.pack('<4sII', b'glTF', 2, 12 + 8 + len(text) + 8 + len(bin_)))
        f.write(struct.pack('<I4s', len(text), b'JSON') + text)
        f.write(struct.pack('<I4s', len(bin_), b'BIN\0') + bytes(bin_))


if __name__ == '__main__':
    main()
