"""Converts a mesh, opens the scene, ray-casts a depth image into a numpy
array and saves it with matplotlib (docs/python.md).

    python3 depth_image.py [MESH]     (default: sample-knot.drc)
"""
import lsvdag
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import sys

# The sample mesh that ships in the repository (tests/data), at L = 10.
lsvdag.convert(sys.argv[1] if len(sys.argv) > 1 else "sample-knot.drc", "knot.lsvdag",
               levels=10, force=True)
v = lsvdag.open("knot.lsvdag")
print(v.levels, v.voxel_count, v.transform)

# A camera in world coordinates, looking at the middle of the occupied box.
box = v.occupied_box()
lo = v.voxel_to_world([box["lo"]])[0]
hi = v.voxel_to_world([box["hi"]])[0]
centre = (lo + hi) / 2
eye = centre + 2.4 * (hi - lo) * np.array([0.55, 0.45, 1.0])
origins, directions = lsvdag.camera_rays(v, eye, centre, width=640, height=480, fov=40)

hits = v.cast_rays(origins, directions)
# With these directions t is the depth along the camera axis, in world units:
# near bright, far dark.
t = hits.t.reshape(480, 640)
hit = hits.hit.reshape(480, 640)
near, far = t[hit].min(), t[hit].max()
rgb = plt.cm.magma(1.0 - (t - near) / (far - near))[:, :, :3]
rgb[~hit] = 0.93  # background
print(f"{hit.mean():.1%} of the rays hit, depth {near:.2f} to {far:.2f}")
plt.imsave("knot-depth.png", rgb)
