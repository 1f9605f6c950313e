"""Tests of the lsvdag Python module: results equal to the command-line tools
on the same files, numpy round trips, errors, and cancelled calls.

Run by ctest (python.pytest) with PYTHONPATH set to the build's python/
folder and LSVDAG_*_EXE naming the tools."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import lsvdag

CONVERT = os.environ.get("LSVDAG_CONVERT_EXE", "lsvdag-convert")
INFO = os.environ.get("LSVDAG_INFO_EXE", "lsvdag-info")
DIFF = os.environ.get("LSVDAG_DIFF_EXE", "lsvdag-diff")
RENDER = os.environ.get("LSVDAG_RENDER_EXE", "lsvdag-render")
VALIDATE = os.environ.get("LSVDAG_VALIDATE_EXE", "lsvdag-validate")
SAMPLE = os.environ["LSVDAG_SAMPLE_MESH"]


def tool(*args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


@pytest.fixture(scope="module")
def knot(tmp_path_factory):
    """The sample mesh at L = 8, converted by lsvdag-convert."""
    path = tmp_path_factory.mktemp("knot") / "knot8.lsvdag"
    tool(CONVERT, SAMPLE, path, "--levels", "8", "-q")
    return path


def as_set(cells):
    return set(map(tuple, np.asarray(cells).tolist()))


# --- the tools' work ---------------------------------------------------------

def test_open_matches_lsvdag_info(knot):
    v = lsvdag.open(knot)
    expected = json.loads(tool(INFO, knot, "--json"))
    assert v.levels == expected["levels"] == 8
    assert v.voxel_count == expected["voxels"]
    assert v.mapped
    assert lsvdag.info(knot) == expected


def test_info_of_a_mesh_matches_lsvdag_info():
    expected = json.loads(tool(INFO, SAMPLE, "--levels", "6", "--json"))
    got = lsvdag.info(SAMPLE, levels=6)
    for key in ("levels", "voxels", "nodes_per_height", "metadata"):
        assert got[key] == expected[key], key


@pytest.mark.parametrize("options,args", [
    ({"levels": 8}, ["--levels", "8"]),
    ({"levels": 8, "lossy": True, "max_error": "1%", "encoding": "compact"},
     ["--levels", "8", "--lossy", "--max-error", "1%", "--encoding", "compact"]),
    ({"levels": 7, "zstd": True, "bbox": (-1, -1, -1, 1, 1, 1)},
     ["--levels", "7", "--zstd", "--bbox", "-1", "-1", "-1", "1", "1", "1"]),
])
def test_convert_writes_the_bytes_lsvdag_convert_writes(tmp_path, options, args):
    mine, theirs = tmp_path / "py.lsvdag", tmp_path / "app.lsvdag"
    stats = lsvdag.convert(SAMPLE, mine, **options)
    tool(CONVERT, SAMPLE, theirs, "-q", *args)
    assert mine.read_bytes() == theirs.read_bytes()
    assert stats["output"] == str(mine)
    assert stats["voxels"] == lsvdag.open(mine).voxel_count
    if options.get("lossy"):
        assert 0 < stats["lossy"]["error"] <= 0.01


def test_convert_to_vdb_and_back(tmp_path, knot):
    vdb = tmp_path / "k.vdb"
    lsvdag.convert(knot, vdb)
    again, app = tmp_path / "again.lsvdag", tmp_path / "app.lsvdag"
    lsvdag.convert(vdb, again)
    tool(CONVERT, vdb, app, "-q")
    assert again.read_bytes() == app.read_bytes()
    # The grid's own extent places the scene again: the same voxels, moved.
    assert lsvdag.open(again).voxel_count == lsvdag.open(knot).voxel_count


def test_diff_matches_lsvdag_diff(tmp_path, knot):
    lossy = tmp_path / "lossy.lsvdag"
    lsvdag.convert(knot, lossy, lossy=True, max_error="2%")
    expected = json.loads(tool(DIFF, knot, lossy, "--json"))
    got = lsvdag.diff(knot, lossy)
    assert got == expected
    assert 0 < got["differing"]


# --- queries and numpy round trips -------------------------------------------

def test_voxels_contains_and_boxes_agree(knot):
    v = lsvdag.open(knot)
    cells = v.voxels()
    assert cells.dtype == np.uint32 and cells.shape == (v.voxel_count, 3)
    assert v.contains(cells).all()
    rng = np.random.default_rng(7)
    points = rng.integers(-4, 260, size=(5000, 3))
    got = v.contains(points)
    solid = as_set(cells)
    assert got.tolist() == [tuple(p) in solid for p in points.tolist()]
    lo, hi = (40, 50, 60), (140, 150, 160)
    inside = [c for c in solid if all(lo[i] <= c[i] < hi[i] for i in range(3))]
    assert v.count_in_box(lo, hi) == len(inside)
    assert as_set(v.voxels(lo=lo, hi=hi)) == set(inside)
    chunks = list(v.iter_voxels(chunk=500))
    assert len(chunks) > 1 and all(0 < len(c) <= 500 for c in chunks)
    assert sum(len(c) for c in chunks) == v.voxel_count
    assert as_set(np.concatenate(chunks)) == solid


def test_levels_of_detail_are_max_pooled(knot):
    v = lsvdag.open(knot)
    fine = v.voxels()
    for lod in (1, 3):
        coarse = as_set(v.voxels(lod=lod))
        assert coarse == as_set(fine >> lod)
        assert v.contains(np.array(sorted(coarse)) << lod, lod=lod).all()
        out = tool(INFO, knot, "--contains", *((fine[0] >> lod) << lod), "--lod", lod, "--json")
        assert json.loads(out)["contains"] is True
    assert lsvdag.open(knot, lod=2).finest_lod == 2


def test_from_voxels_and_from_dense_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    dense = rng.random((20, 9, 13)) < 0.3
    s = lsvdag.from_dense(dense)
    assert s.levels == 5 and s.voxel_count == int(dense.sum())
    back = np.zeros((32, 32, 32), bool)
    cells = s.view().voxels()
    back[tuple(cells.T)] = True
    assert (back[:20, :9, :13] == dense).all() and back.sum() == dense.sum()
    coords = np.argwhere(dense)
    again = lsvdag.from_voxels(np.concatenate([coords, coords[:10]]), 5)  # duplicates allowed
    assert lsvdag.diff(s, again)["differing"] == 0
    path = tmp_path / "dense.lsvdag"
    s.save(path, encoding="symmetric-cross")
    tool(VALIDATE, path)
    assert lsvdag.open(path).voxel_count == s.voxel_count
    assert as_set(lsvdag.open(path).voxels()) == as_set(coords)


def test_cast_rays_meets_the_first_solid_voxel_of_each_row():
    rng = np.random.default_rng(11)
    dense = rng.random((16, 16, 16)) < 0.05
    v = lsvdag.from_dense(dense).view()
    ys, zs = np.meshgrid(np.arange(16), np.arange(16), indexing="ij")
    origins = np.stack([np.full(ys.size, -3.0), ys.ravel() + 0.5, zs.ravel() + 0.5], axis=1)
    hits = v.cast_rays(origins, [1.0, 0.0, 0.0])
    for i, (y, z) in enumerate(zip(ys.ravel(), zs.ravel())):
        row = np.nonzero(dense[:, y, z])[0]
        assert hits.hit[i] == (row.size > 0)
        if row.size:
            assert tuple(hits.cell[i]) == (row[0], y, z)
            assert hits.t[i] == pytest.approx(row[0] + 3.0)
            assert tuple(hits.normal[i]) == (-1, 0, 0)
        else:
            assert np.isinf(hits.t[i])


def test_a_cone_gives_each_ray_its_level_of_detail():
    """A constant cone width w stops the walk at cells of 2^floor(log2 w):
    the hits of a cast at that lod, with Hits.lod saying so."""
    rng = np.random.default_rng(5)
    v = lsvdag.from_dense(rng.random((32, 32, 32)) < 0.02).view()
    origins = rng.uniform(-8, 40, (500, 3))
    directions = rng.uniform(0, 32, (500, 3)) - origins
    for k in range(4):
        plain = v.cast_rays(origins, directions, lod=k)
        coned = v.cast_rays(origins, directions, cone_width=1.5 * 2 ** k)
        assert (coned.hit == plain.hit).all() and plain.hit.sum() > 0
        assert (coned.lod[coned.hit] == k).all()
        assert (coned.cell == plain.cell).all() and (coned.t == plain.t).all()
    spread = v.cast_rays(origins, directions, cone_spread=3.0)  # directions are ~30 long
    assert (spread.lod[spread.hit] > 0).any()


def test_shadow_rays_find_what_hides_the_light():
    """A floor with a roof over part of it, lit from above: the floor under
    the roof is in shadow, beside it lit."""
    floor = [[x, 0, z] for x in range(32) for z in range(32)]
    roof = [[x, 10, z] for x in range(8, 16) for z in range(8, 16)]
    v = lsvdag.from_voxels(floor + roof, 5).view()
    origins = [[4.5, 5.5, 12.5], [12.5, 5.5, 12.5], [20.5, 5.5, 12.5]]
    hits = v.cast_rays(origins, [0.0, -1.0, 0.0], shadows=True, to_light=(0.0, 1.0, 0.0))
    assert hits.hit.all()
    assert list(hits.shadowed) == [False, True, False]
    assert not v.cast_rays(origins, [0.0, -1.0, 0.0]).shadowed.any()
    with pytest.raises(ValueError, match="to_light must be three finite numbers"):
        v.cast_rays(origins, [0.0, -1.0, 0.0], shadows=True, to_light=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="cone_width and cone_spread"):
        v.cast_rays(origins, [0.0, -1.0, 0.0], cone_spread=-1.0)


def test_camera_rays_are_the_rays_lsvdag_render_casts(tmp_path, knot):
    """The rays without a hit are exactly the background pixels of the
    picture lsvdag-render draws with the same camera."""
    import re
    matplotlib_image = pytest.importorskip("matplotlib.image")
    png = tmp_path / "k.png"
    out = tool(RENDER, knot, "-o", png, "--width", 96, "--height", 64, "--up", "z")
    m = re.search(r"--eye (\S+) (\S+) (\S+) --target (\S+) (\S+) (\S+) --up z --fov (\S+)", out)
    eye, target = [float(x) for x in m.groups()[:3]], [float(x) for x in m.groups()[3:6]]
    v = lsvdag.open(knot)
    origins, directions = lsvdag.camera_rays(v, eye, target, 96, 64, float(m.group(7)), "z")
    hits = v.cast_rays(origins, directions)
    image = matplotlib_image.imread(str(png))[:, :, :3]
    background = np.all(np.abs(image - np.array([236, 239, 244]) / 255.0) < 1e-3, axis=2)
    assert 0 < hits.hit.sum() < hits.hit.size
    assert (background.ravel() == ~hits.hit).all()


def test_world_coordinates_round_trip():
    s = lsvdag.from_voxels([[1, 2, 3]], 4, voxel_size=0.25, origin=(10.0, -2.0, 0.5))
    v = s.view()
    assert v.transform == {"origin": (10.0, -2.0, 0.5), "voxel_size": 0.25}
    w = v.voxel_to_world([[1, 2, 3]])
    assert w.tolist() == [[10.25, -1.5, 1.25]]
    assert v.world_to_voxel(w).tolist() == [[1.0, 2.0, 3.0]]


# --- errors ------------------------------------------------------------------

def test_errors_carry_the_status_code_and_leave_no_output(tmp_path, knot):
    with pytest.raises(lsvdag.Error) as e:
        lsvdag.open(tmp_path / "missing.lsvdag")
    assert e.value.code == "io_error" and "missing.lsvdag: cannot open" in str(e.value)
    damaged = tmp_path / "damaged.lsvdag"
    damaged.write_bytes(knot.read_bytes()[:200])
    with pytest.raises(lsvdag.Error) as e:
        lsvdag.open(damaged)
    assert e.value.code in ("corrupt_file", "invalid_input", "unsupported_format")
    out = tmp_path / "o.lsvdag"
    with pytest.raises(lsvdag.Error):
        lsvdag.convert(damaged, out)
    assert not out.exists()
    with pytest.raises(ValueError, match="--levels is required"):
        lsvdag.convert(SAMPLE, out)
    with pytest.raises(ValueError, match="no-such-option"):
        lsvdag.convert(SAMPLE, out, levels=6, no_such_option=1)
    assert not out.exists()
    out.write_bytes(b"keep me")
    with pytest.raises(ValueError, match="exists; it is kept"):
        lsvdag.convert(SAMPLE, out, levels=6)
    assert out.read_bytes() == b"keep me"
    lsvdag.convert(SAMPLE, out, levels=6, force=True)
    assert lsvdag.open(out).levels == 6
    with pytest.raises(lsvdag.Error) as e:
        lsvdag.from_voxels([[0, 0, 16]], 4)
    assert e.value.code == "invalid_argument"
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        lsvdag.open(knot).contains(np.zeros((4, 2)))
    with pytest.raises(lsvdag.Error, match="lod 9 outside"):
        lsvdag.open(knot).voxels(lod=9)


def test_a_progress_callback_sees_phases_and_can_cancel(tmp_path):
    seen = []
    out = tmp_path / "o.lsvdag"
    lsvdag.convert(SAMPLE, out, levels=9, progress=lambda phase, done, total: seen.append(phase))
    assert seen[0] == "read" and "voxelize" in seen and seen[-1] == "write"
    out2 = tmp_path / "cancelled.lsvdag"
    with pytest.raises(lsvdag.Error) as e:
        lsvdag.convert(SAMPLE, out2, levels=9, progress=lambda *a: False)
    assert e.value.code == "cancelled"
    assert not out2.exists()

    def boom(*a):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        lsvdag.convert(SAMPLE, out2, levels=9, progress=boom)
    assert not out2.exists()
    assert sorted(os.listdir(tmp_path)) == ["o.lsvdag"]


def test_ctrl_c_stops_a_long_conversion(tmp_path):
    """SIGINT to a Python process in the middle of a conversion: a
    KeyboardInterrupt soon after, and no output."""
    out = tmp_path / "big.lsvdag"
    code = ("import lsvdag, sys\n"
            "print('started', flush=True)\n"
            f"lsvdag.convert({SAMPLE!r}, {str(out)!r}, levels=13, lossy=True)\n")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.5)
    start = time.monotonic()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert time.monotonic() - start < 10
    assert p.returncode != 0 and "KeyboardInterrupt" in err, err
    assert not out.exists()
    assert os.listdir(tmp_path) == []


def test_the_documented_example_runs(tmp_path):
    """python/examples/depth_image.py, the worked example of docs/python.md."""
    example = os.path.join(os.path.dirname(__file__), "..", "examples", "depth_image.py")
    r = subprocess.run([sys.executable, example, SAMPLE], cwd=tmp_path, capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    assert "of the rays hit" in r.stdout
    assert (tmp_path / "knot-depth.png").read_bytes()[1:4] == b"PNG"


def test_the_type_stubs_cover_the_api():
    """Every public name of the module and every method of View and Scene has
    a stub in __init__.pyi, and every stub names something real."""
    import ast
    stub = ast.parse(open(os.path.join(os.path.dirname(lsvdag.__file__), "__init__.pyi")).read())
    top, members = set(), {}
    for node in stub.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        if isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
    assert set(lsvdag.__all__) - {"MAX_LEVELS"} <= top
    for cls in ("View", "Scene"):
        public = {n for n in dir(getattr(lsvdag, cls)) if not n.startswith("_")}
        assert public == members[cls], cls
    for name in top - {"Error", "Hits", "__version__", "MAX_LEVELS"}:
        assert callable(getattr(lsvdag, name)), name


def test_every_bad_argument_is_a_clear_error_and_writes_nothing(tmp_path, knot):
    v = lsvdag.open(knot)
    with pytest.raises(ValueError, match="3-D array, not 2-D"):
        lsvdag.from_dense(np.zeros((4, 4), bool))
    with pytest.raises(ValueError, match="needs 21 levels, more than 20"):
        # A broadcast view: the shape alone, no memory.
        lsvdag.from_dense(np.broadcast_to(np.zeros(1, bool), ((1 << 20) + 1, 1, 1)))
    with pytest.raises(ValueError, match="origin must be three numbers"):
        lsvdag.from_voxels([[0, 0, 0]], 4, origin=(0.0, 0.0))
    with pytest.raises(lsvdag.Error, match="levels 0 outside"):
        lsvdag.from_voxels([[0, 0, 0]], 0)
    with pytest.raises(ValueError, match="up must be x, y or z"):
        lsvdag.camera_rays(v, (0, 0, 1), (0, 0, 0), 4, 4, up="w")
    with pytest.raises(ValueError, match="chunk must be at least 1"):
        next(v.iter_voxels(chunk=0))
    with pytest.raises(ValueError, match="same number of rows"):
        v.cast_rays(np.zeros((4, 3)), np.ones((2, 3)))
    with pytest.raises(TypeError, match="two paths or two Scenes"):
        lsvdag.diff(knot, lsvdag.from_voxels([[0, 0, 0]], 8))
    s = lsvdag.from_voxels([[1, 2, 3]], 4)
    with pytest.raises(lsvdag.Error, match="unknown encoding 'zip'") as e:
        s.save(tmp_path / "a.lsvdag", encoding="zip")
    assert e.value.code == "invalid_argument"
    kept = tmp_path / "kept.lsvdag"
    kept.write_bytes(b"keep me")
    with pytest.raises(lsvdag.Error, match="exists; it is kept. Give force=True"):
        s.save(kept)
    assert kept.read_bytes() == b"keep me"
    s.save(kept, force=True)
    assert lsvdag.open(kept).voxel_count == 1
    with pytest.raises(lsvdag.Error) as e:
        s.save(tmp_path / "no-such-folder" / "a.lsvdag")
    assert e.value.code == "io_error"
    assert sorted(os.listdir(tmp_path)) == ["kept.lsvdag"]
