"""liblsvdag from Python: sparse voxel DAGs with numpy.

Open a scene and query it::

    import lsvdag
    v = lsvdag.open("bunny.lsvdag")          # memory-mapped, nothing decoded
    print(v.levels, v.voxel_count)
    v.contains([[10, 20, 30], [0, 0, 0]])    # -> array([ True, False])
    hits = v.cast_rays(origins, directions)  # (N, 3) arrays in, arrays out

Build one from numpy and save it::

    s = lsvdag.from_dense(occupancy)         # a 3-D bool array, indexed [x, y, z]
    s.save("grid.lsvdag")

Run the tools' work with the tools' options::

    stats = lsvdag.convert("bunny.ply", "bunny.lsvdag", levels=12, lossy=True,
                           max_error="1%", encoding="symmetric-cross")
    lsvdag.info("bunny.lsvdag")              # what `lsvdag-info --json` prints
    lsvdag.diff("a.lsvdag", "b.lsvdag")      # what `lsvdag-diff --json` prints

Coordinates are voxel coordinates: voxel (i, j, k) is the unit cube
[i, i+1) x [j, j+1) x [k, k+1) of the scene cube [0, 2^levels)^3;
View.voxel_to_world and View.world_to_voxel convert with the scene's
transform. Errors raise lsvdag.Error, whose .code names the library's status
("io_error", "invalid_input", "corrupt_file", ...); bad arguments raise
ValueError or TypeError. Long calls release the GIL and stop on Ctrl-C
(KeyboardInterrupt); a progress callable called as progress(phase, done,
total) may return False to cancel (lsvdag.Error with code "cancelled").
"""

import json as _json
import math as _math
from typing import NamedTuple as _NamedTuple

import numpy as _np

from . import _lsvdag
from ._lsvdag import Error, Scene, View

__version__ = _lsvdag.__version__
MAX_LEVELS = _lsvdag.max_levels

__all__ = [
    "Error", "Hits", "Scene", "View", "camera_rays", "convert", "diff", "from_dense",
    "from_voxels", "info", "open", "read_scene", "MAX_LEVELS",
]


class Hits(_NamedTuple):
    """What View.cast_rays returns, one row per ray.

    hit: bool (N,), whether the ray met a solid cell.
    t: float64 (N,), the ray parameter where it enters the cell (inf without a hit).
    cell: uint32 (N, 3), the cell met, in cells of its level of detail `lod`.
    normal: int8 (N, 3), the outward normal of the face entered (zeros when the
    ray starts inside the cell or there is no hit).
    lod: int8 (N,), the level of detail of the cell: the cast's, or coarser where
    the ray's cone stopped it (0 without a hit).
    shadowed: bool (N,), with shadows=True: the hit's shadow ray met a solid cell.
    """

    hit: _np.ndarray
    t: _np.ndarray
    cell: _np.ndarray
    normal: _np.ndarray
    lod: _np.ndarray
    shadowed: _np.ndarray


def open(path, lod=0, levels=0, threads=0, progress=None):  # noqa: A001 (as io.open)
    """A read-only View of the scene at `path`.

    A .lsvdag file is memory-mapped (with lod > 0 only the heights that level
    of detail needs are read). A mesh (.obj .ply .stl .drc, with `levels`), a
    .vdb, .svdag, .esvdag or .ssvdag file is built in memory first, with
    `threads` workers (0: all cores) and `progress` as for convert().
    """
    return _lsvdag.open(str(path), lod, levels, threads, progress)


def read_scene(path, levels=0, threads=0, progress=None):
    """The scene at `path` as a Scene in memory (a .lsvdag file decoded, any
    other input built as open() builds it)."""
    return _lsvdag.read_scene(str(path), levels, threads, progress)


def from_voxels(coords, levels, voxel_size=1.0, origin=(0.0, 0.0, 0.0), threads=0):
    """A Scene holding the voxels `coords`, an (N, 3) integer array of voxel
    coordinates in [0, 2^levels) (duplicates allowed), with world transform
    world = origin + voxel_size * voxel."""
    return _lsvdag.from_voxels(coords, int(levels), float(voxel_size), list(origin), threads)


def from_dense(occupancy, voxel_size=1.0, origin=(0.0, 0.0, 0.0), threads=0):
    """A Scene of the True cells of a 3-D array indexed [x, y, z], in the
    least number of levels (at least 1) whose cube holds its shape."""
    a = _np.asarray(occupancy)
    if a.ndim != 3:
        raise ValueError(f"occupancy must be a 3-D array, not {a.ndim}-D")
    side = max(max(a.shape), 2)
    levels = max(1, int(_math.ceil(_math.log2(side))))
    if levels > MAX_LEVELS:
        raise ValueError(f"occupancy of shape {a.shape} needs {levels} levels, "
                         f"more than {MAX_LEVELS}")
    coords = _np.argwhere(a != 0)
    return from_voxels(coords, levels, voxel_size, origin, threads)


def _cast_rays(self, origins, directions, lod=0, t_min=0.0, t_max=1e300, threads=0,
               cone_width=0.0, cone_spread=0.0, shadows=False, to_light=(0.0, 1.0, 0.0)):
    """The first solid cell at level of detail `lod` along each ray
    origin + t * direction, t in [t_min, t_max], in voxel coordinates.

    `origins` is (N, 3); `directions` is (N, 3), or one direction for all
    rays. Cast on `threads` threads (0: all cores) with the GIL released.
    A cone gives each ray its own level of detail: the walk stops at a cube of
    side s entered at t when s <= cone_width + cone_spread * t (Hits.lod says
    where). With shadows=True each hit casts one shadow ray towards `to_light`
    (lsvdag::shadowRay) and Hits.shadowed says whether it met a solid cell.
    Returns Hits(hit, t, cell, normal, lod, shadowed) as numpy arrays.
    """
    d = _lsvdag.View._cast_rays_native(self, origins, directions, lod, t_min, t_max, threads,
                                       cone_width, cone_spread, shadows, list(to_light))
    return Hits(d["hit"], d["t"], d["cell"], d["normal"], d["lod"], d["shadowed"])


def _iter_voxels(self, lod=0, chunk=1 << 20):
    """The solid cells at `lod` as (n, 3) uint32 arrays of at most about
    `chunk` rows each (the cells of whole sub-cubes; a sub-cube of one cell
    is never split), for scenes too big for one array. Together they are
    exactly what voxels(lod) returns."""
    if chunk < 1:
        raise ValueError("chunk must be at least 1")
    side = 1 << self.levels
    cell = 1 << max(lod, self.finest_lod)
    stack = [((0, 0, 0), side)]
    while stack:
        lo, s = stack.pop()
        hi = tuple(c + s for c in lo)
        n = self.count_in_box(lo, hi, lod)
        if n == 0:
            continue
        if n <= chunk or s <= cell:
            yield self.voxels(lod, lo, hi)
            continue
        h = s // 2
        for octant in reversed(range(8)):
            stack.append(((lo[0] + h * (octant & 1), lo[1] + h * (octant >> 1 & 1),
                           lo[2] + h * (octant >> 2 & 1)), h))


def _save(self, path, encoding="svdag", zstd=False, force=False):
    """Writes the scene to a .lsvdag file at `path` in `encoding` (svdag,
    compact, symmetric, compact-cross or symmetric-cross), its node section
    compressed with zstd if asked; an existing file is kept unless
    force=True."""
    _native_save(self, str(path), encoding, zstd, force)


_native_save = Scene.save
Scene.save = _save
View._cast_rays_native = View.cast_rays
View.cast_rays = _cast_rays
View.iter_voxels = _iter_voxels
View.__repr__ = lambda v: (f"<lsvdag.View {v.path!r}: {v.levels} levels, "
                           f"{v.voxel_count} voxels>")
Scene.__repr__ = lambda s: (f"<lsvdag.Scene: {s.levels} levels, {s.voxel_count} voxels, "
                            f"{s.node_count} nodes>")


def camera_rays(view, eye, target, width=800, height=600, fov=40.0, up="y"):
    """The rays of a pinhole camera, one through each pixel's centre, as
    lsvdag-render casts them: (origins, directions), (width * height, 3)
    arrays in `view`'s voxel coordinates, row by row from the top left.

    `eye` and `target` are world coordinates (the summary line of
    lsvdag-render prints the camera of each picture), `fov` the vertical field
    of view in degrees and `up` the world up axis, "x", "y" or "z".
    """
    axes = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
    fronts = {"x": (0.0, 0.0, 1.0), "y": (0.0, 0.0, 1.0), "z": (0.0, -1.0, 0.0)}
    if up not in axes:
        raise ValueError(f"up must be x, y or z, not {up!r}")
    eye, target = _np.asarray(eye, float), _np.asarray(target, float)
    forward = (target - eye) / _np.linalg.norm(target - eye)
    hint = _np.asarray(axes[up])
    if _np.linalg.norm(_np.cross(forward, hint)) < 1e-6:  # looking along the up axis
        hint = _np.asarray(fronts[up])
    right = _np.cross(forward, hint)
    right /= _np.linalg.norm(right)
    cam_up = _np.cross(right, forward)
    tan_half = _math.tan(fov * _math.pi / 360.0)
    px = _np.arange(width) + 0.5
    py = _np.arange(height) + 0.5
    sx = (2.0 * px / width - 1.0) * tan_half * (width / height)
    sy = (1.0 - 2.0 * py / height) * tan_half
    world_dirs = (forward[None, None, :] + sx[None, :, None] * right[None, None, :]
                  + sy[:, None, None] * cam_up[None, None, :]).reshape(-1, 3)
    origin = view.world_to_voxel(eye[None, :])
    ends = view.world_to_voxel(eye[None, :] + world_dirs)
    return _np.broadcast_to(origin, ends.shape).copy(), ends - origin


def _option_args(options):
    args = []
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            args.append(flag)
            args.extend(str(v) for v in value)
        else:
            args.extend([flag, str(value)])
    return args


def convert(src, dst, progress=None, **options):
    """Converts `src` to `dst` as `lsvdag-convert SRC DST --OPTION VALUE...`
    does, with the same options and checks; returns the statistics that
    `--stats-json` writes, as a dict.

    Each keyword is an option of lsvdag-convert with dashes as underscores:
    levels=12, lossy=True, max_error="2%", encoding="compact", zstd=True,
    memory_limit="4G", lod=2, bbox=(x0, y0, z0, x1, y1, z1), force=True,
    threads=4, stats_json="run.json"... True gives a flag, False or None
    leaves it out. An existing `dst` is kept unless force=True. Usage errors
    raise ValueError with the tool's message; a failed conversion raises
    lsvdag.Error and leaves no file at `dst`.
    """
    args = [str(src), str(dst)] + _option_args(options)
    return _json.loads(_lsvdag.convert_args(args, progress))


def info(path, levels=0, threads=0, progress=None):
    """What `lsvdag-info --json PATH` prints, as a dict (a mesh needs
    `levels`; it and .vdb and .svdag files are built in memory first)."""
    return _json.loads(_lsvdag.info_json(str(path), levels, threads, progress))


def diff(a, b, levels=0, threads=0):
    """The voxels of A and of B, how many are set in exactly one, and the
    error (that count over A's voxels), as `lsvdag-diff --json` prints them.
    A and B are paths (meshes need `levels`) or Scenes."""
    if isinstance(a, Scene) and isinstance(b, Scene):
        return _lsvdag.diff_scenes(a, b)
    if isinstance(a, Scene) or isinstance(b, Scene):
        raise TypeError("diff() compares two paths or two Scenes")
    return _lsvdag.diff_paths(str(a), str(b), levels, threads)
