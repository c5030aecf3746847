"""The Python module against closed forms, against the CLI's own output, and on bad input.

Run by ctest (python.pytest) with PYTHONPATH at the build's python/ folder, TPDE_CLI the tpde-cl
binary and TPDE_SCENES the bundled scenes.
"""

import os
import subprocess
import threading
import _thread
import time

import numpy as np
import pytest

import tpde

CLI = os.environ.get("TPDE_CLI", "tpde-cl")
SCENES = os.environ.get("TPDE_SCENES", os.path.join(os.path.dirname(__file__), "..", "..", "scenes"))
CORNELL = os.path.join(SCENES, "cornell-box.obj")


def grid(n, size, z=0.0, flip=False):
    """An n x n quad grid of side `size` centred on the z axis at height z, as two triangles a
    quad, counter-clockwise seen from +z (from -z with flip)."""
    t = np.linspace(-size / 2, size / 2, n + 1)
    x, y = np.meshgrid(t, t, indexing="ij")
    pos = np.stack([x.ravel(), y.ravel(), np.full(x.size, z)], axis=1)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    tri = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return pos, (tri[:, ::-1] if flip else tri)


def lambert(points, normal, polygon, radiance):
    """Irradiance at each point (unit `normal`) from a uniform Lambertian polygon seen whole: Lambert's
    formula, E = L/2 * sum over edges of the angle they subtend times n . (edge plane normal)."""
    e = np.zeros(len(points))
    for k in range(len(polygon)):
        a = polygon[k] - points
        b = polygon[(k + 1) % len(polygon)] - points
        g = np.cross(a, b)
        g /= np.linalg.norm(g, axis=1, keepdims=True)
        cos = np.sum(a * b, axis=1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
        e += np.arccos(np.clip(cos, -1, 1)) * (g @ normal)
    return radiance / 2 * np.abs(e)


def light_over_floor(light_ke=10.0):
    """A 2 x 2 floor (Kd 0.5, facing +z) under a 0.5 x 0.5 light at height 1 facing down (Kd 0):
    the floor's irradiance is the light's direct light alone (what it reflects meets only the
    light's black back or leaves), in closed form."""
    fp, ft = grid(16, 2.0)
    lp, lt = grid(2, 0.5, z=1.0, flip=True)
    pos = np.concatenate([fp, lp])
    tri = np.concatenate([ft, lt + len(fp)])
    kd = np.concatenate([np.full((len(ft), 3), 0.5), np.zeros((len(lt), 3))])
    ke = np.concatenate([np.zeros((len(ft), 3)), np.full((len(lt), 3), light_ke)])
    meshes = np.concatenate([np.zeros(len(ft)), np.ones(len(lt))]).astype(int)
    scene = tpde.Scene(pos, tri, kd=kd, ke=ke, meshes=meshes, mesh_names=["floor", "light"], name="light-over-floor")
    square = np.array([[-0.25, -0.25, 1.0], [0.25, -0.25, 1.0], [0.25, 0.25, 1.0], [-0.25, 0.25, 1.0]])
    return scene, square


def floor_vertices(result, inner=0.8):
    p = result.positions
    up = result.normals[:, 2] > 0.9
    return np.flatnonzero(up & (np.abs(p[:, 2]) < 1e-6) & (np.abs(p[:, 0]) < inner) & (np.abs(p[:, 1]) < inner))


@pytest.mark.parametrize("direct", ["rays", "photons"])
def test_light_over_floor_matches_lambert(direct):
    scene, square = light_over_floor()
    r = tpde.solve(scene, photons=400_000, device="cpu", refine="none", direct=direct, seed=3)
    v = floor_vertices(r)
    assert len(v) > 100
    exact = lambert(r.positions[v], np.array([0.0, 0.0, 1.0]), square, 10.0)
    e = r.irradiance[v, 0]
    rel = r.stderr[v, 0] / e
    assert np.all(rel > 0)
    # Against the pooled relative error bar (a side's own bar from the shadow rays' 16 replicates
    # is itself noisy): honest or wider bars (Sobol photons) give z a spread of at most about one;
    # a bias or a wrong unit shows as a mean square far above it.
    z = (e / exact - 1) / np.sqrt(np.mean(rel**2))
    assert np.mean(z**2) < 2.0, (direct, np.mean(z**2))
    assert np.max(np.abs(z)) < 6.0, (direct, np.max(np.abs(z)))
    # Radiosity is B = rho E on the floor (no emission).
    np.testing.assert_allclose(r.radiosity[v], 0.5 * r.irradiance[v], rtol=1e-6)


def closed_box(kd, ke, n=4):
    """A unit cube whose faces face inward, every one Kd = kd and Ke = ke: the furnace."""
    faces = []
    p, t = grid(n, 1.0, z=-0.5, flip=False)  # the floor z = -0.5, facing +z (inward)
    rot = [np.eye(3),
           np.array([[1, 0, 0], [0, -1, 0], [0, 0, -1]]),   # ceiling, facing -z
           np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]]),    # wall y = +0.5, facing -y
           np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]]),    # wall y = -0.5, facing +y
           np.array([[0, 0, -1], [0, 1, 0], [1, 0, 0]]),    # wall x = +0.5, facing -x
           np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]])]    # wall x = -0.5, facing +x
    pos, tri = [], []
    for m in rot:
        tri.append(t + sum(len(q) for q in pos))
        pos.append(p @ m.T)
    return tpde.Scene(np.concatenate(pos), np.concatenate(tri), kd=kd, ke=ke, name="furnace")


def test_furnace_reads_its_closed_form():
    rho, le = 0.5, 1.0
    r = tpde.solve(closed_box(rho, le), photons=300_000, device="cpu", seed=5)
    exact = np.pi * le / (1 - rho)  # E = B everywhere, B = pi Le + rho E
    e = r.irradiance[:, 0]
    sigma = r.stderr[:, 0]
    z = (e - exact) / sigma  # the photons' bars (the direct light, pi Le from every direction, is exact)
    assert np.mean(z**2) < 2.0, np.mean(z**2)
    assert np.max(np.abs(z)) < 5.0, np.max(np.abs(z))
    # Nothing above what the lights can deliver: B is at most pi Le / (1 - rho) beyond the noise.
    assert np.all(r.radiosity[:, 0] <= exact + 6 * r.radiosity[:, 0] * sigma / e)


def read_ply(path):
    """A binary little-endian PLY's vertex properties as named float arrays (a reader of its own)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().splitlines()
    count = next(int(l.split()[2]) for l in header if l.startswith("element vertex"))
    names, types = [], []
    for line in header:
        w = line.split()
        if w[0] == "property" and w[1] != "list":
            names.append(w[2])
            types.append({"float": "<f4", "uchar": "u1", "int": "<i4"}[w[1]])
        if w[0] == "element" and w[1] == "face":
            break
    return np.frombuffer(data, dtype=np.dtype(list(zip(names, types))), count=count, offset=end)


def test_arrays_equal_the_cli_ply_bit_for_bit(tmp_path):
    out = tmp_path / "cli.ply"
    flags = ["--photons", "50k", "--seed", "7", "--device", "cpu"]
    subprocess.run([CLI, CORNELL, *flags, "-q", "-o", str(out)], check=True)
    ply = read_ply(out)
    r = tpde.solve(tpde.load(CORNELL), photons="50k", seed=7, device="cpu")
    assert len(ply) == r.irradiance.shape[0]
    for c, ch in enumerate("rgb"):
        assert np.array_equal(ply["irradiance_" + ch], r.irradiance[:, c].astype(np.float32))
        assert np.array_equal(ply["radiosity_" + ch], r.radiosity[:, c].astype(np.float32))
        assert np.array_equal(ply["back_irradiance_" + ch], r.irradiance_back[:, c].astype(np.float32))
        assert np.array_equal(ply["irradiance_stderr_" + ch], r.stderr[:, c].astype(np.float32))
        assert np.array_equal(ply["irradiance_bias_" + ch], r.bias[:, c].astype(np.float32))
    assert np.array_equal(ply["x"], r.positions[:, 0].astype(np.float32))
    # And Result.save writes the same file as the CLI.
    mine = tmp_path / "py.ply"
    r.save(mine)
    assert mine.read_bytes() == out.read_bytes()


def test_result_arrays_are_read_only_views_with_stats():
    r = tpde.solve(tpde.load(CORNELL), photons=20_000, device="cpu", refine="none")
    a = r.irradiance
    assert a.shape == (r.positions.shape[0], 3) and a.dtype == np.float64
    assert not a.flags.writeable
    assert r.triangles.dtype == np.uint32 and r.triangles.max() < len(a)
    del r
    assert np.isfinite(a).all()  # the array keeps the result's memory alive
    s = tpde.solve(tpde.load(CORNELL), photons=20_000, device="cpu", refine="none").stats
    assert s["photons"] == 20_000 and s["vertices"] > 0


def test_per_vertex_materials_average_over_faces():
    pos, tri = grid(2, 1.0)
    kd = np.zeros((len(pos), 3))
    kd[pos[:, 0] > 0] = 0.8
    scene = tpde.Scene(pos, tri, kd=kd, materials_on="vertex")
    assert len(scene.materials) >= 2
    with pytest.raises(ValueError, match="kd must be"):
        tpde.Scene(pos, tri, kd=np.zeros((5, 3)))


def test_bad_input_raises_value_error_naming_file_and_line(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(ValueError, match=r"bad\.obj:4"):
        tpde.load(bad)
    with pytest.raises(ValueError, match="missing.obj"):
        tpde.load(tmp_path / "missing.obj")
    scene = tpde.load(CORNELL)
    with pytest.raises(ValueError, match="--photons"):
        tpde.solve(scene, photons=0)
    with pytest.raises(ValueError, match="--no-such-setting"):
        tpde.solve(scene, no_such_setting=1)
    with pytest.raises(ValueError, match="--output"):
        tpde.solve(scene, output="x.ply")
    with pytest.raises(ValueError, match="--emit"):
        tpde.solve(scene, emit={"no-such-material": 1})
    pos, tri = grid(1, 1.0)
    with pytest.raises(ValueError, match="names vertex 7"):
        tpde.Scene(pos, np.array([[0, 1, 7]]))
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        tpde.Scene(pos, tri, kd=2.0)
    with pytest.raises(ValueError, match="extension"):
        tpde.solve(scene, photons=1000, device="cpu").save(tmp_path / "x.txt")


def test_progress_reaches_the_callback_and_its_error_stops_the_solve():
    seen = []
    tpde.solve(tpde.load(CORNELL), photons=100_000, device="cpu", refine="none",
               progress=lambda phase, done, total: seen.append((phase, done, total)))
    assert any(p.startswith("tracing") for p, _, _ in seen)
    assert all(0 <= d <= t for _, d, t in seen)

    class Stop(Exception):
        pass

    def stop(phase, done, total):
        raise Stop(phase)

    start = time.monotonic()
    with pytest.raises(Stop):
        tpde.solve(tpde.load(CORNELL), photons="20M", device="cpu", progress=stop)
    assert time.monotonic() - start < 20


def test_ctrl_c_cancels_a_solve_cleanly():
    scene = tpde.load(CORNELL)
    timer = threading.Timer(1.0, _thread.interrupt_main)
    timer.start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        tpde.solve(scene, photons="50M", device="cpu")  # about a minute on two cores
    assert time.monotonic() - start < 20
    timer.join()
    # The module is usable again afterwards.
    assert tpde.solve(scene, photons=5_000, device="cpu").irradiance.shape[0] > 0


def test_render_and_saved_result_round_trip(tmp_path):
    r = tpde.solve(tpde.load(CORNELL), photons=20_000, device="cpu", refine="none")
    img = tpde.render(r, size=(64, 48))
    assert img.shape == (48, 64, 3) and img.dtype == np.uint8 and img.max() > 0
    hdr = tpde.render(r, size=(32, 24), linear=True, camera=((278, 273, -800), (278, 273, 0), (0, 1, 0), 39.3))
    assert hdr.shape == (24, 32, 3) and hdr.dtype == np.float32
    path = tmp_path / "r.glb"
    r.save(path)
    back = tpde.load_result(path)
    np.testing.assert_array_equal(back.irradiance, r.irradiance.astype(np.float32).astype(np.float64))
    assert tpde.render(back, size=(16, 12)).shape == (12, 16, 3)


def test_gltf_scene_loads_and_solves(tmp_path):
    """A glTF 2.0 file written here (one emissive square over a grey one) loads as tpde-cl reads it."""
    import base64
    import json
    floor, ft = grid(4, 2.0)
    light, lt = grid(1, 0.5, z=1.0, flip=True)
    pos = np.concatenate([floor, light]).astype(np.float32)
    # Each primitive's indices are relative to its own vertices.
    blob = pos.tobytes() + ft.astype(np.uint32).tobytes() + lt.astype(np.uint32).tobytes()
    doc = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"mesh": 1}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]},
                   {"primitives": [{"attributes": {"POSITION": 2}, "indices": 3, "material": 1}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1]}},
                      {"pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1]}, "emissiveFactor": [1, 1, 1]}],
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(floor) * 12},
                        {"buffer": 0, "byteOffset": len(pos) * 12, "byteLength": len(ft) * 12},
                        {"buffer": 0, "byteOffset": len(floor) * 12, "byteLength": len(light) * 12},
                        {"buffer": 0, "byteOffset": len(pos) * 12 + len(ft) * 12, "byteLength": len(lt) * 12}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(floor), "type": "VEC3",
             "min": floor.min(0).tolist(), "max": floor.max(0).tolist()},
            {"bufferView": 1, "componentType": 5125, "count": ft.size, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5126, "count": len(light), "type": "VEC3",
             "min": light.min(0).tolist(), "max": light.max(0).tolist()},
            {"bufferView": 3, "componentType": 5125, "count": lt.size, "type": "SCALAR"}],
    }
    path = tmp_path / "square.gltf"
    path.write_text(json.dumps(doc))
    scene = tpde.load(path)
    assert scene.triangle_count == len(ft) + len(lt) and scene.emitter_count == len(lt)
    r = tpde.solve(scene, photons=20_000, device="cpu", refine="none")
    assert r.irradiance[:, 0].max() > 0


def test_the_solve_releases_the_gil():
    ticks = []
    running = threading.Event()

    def count():
        running.set()
        while running.is_set():
            ticks.append(1)
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    running.wait()
    start = len(ticks)
    tpde.solve(tpde.load(CORNELL), photons=300_000, device="cpu", refine="none")
    running.clear()
    t.join()
    assert len(ticks) - start > 20  # the other thread ran all along (a held GIL allows about none)


def two_lamps():
    """The light-over-floor scene with two lamps side by side, each its own mesh."""
    fp, ft = grid(12, 2.0)
    ap, at = grid(1, 0.4, z=1.0, flip=True)
    bp, bt = grid(1, 0.4, z=1.0, flip=True)
    ap[:, 0] -= 0.5
    bp[:, 0] += 0.5
    pos = np.concatenate([fp, ap, bp])
    tri = np.concatenate([ft, at + len(fp), bt + len(fp) + len(ap)])
    n = [len(ft), len(at), len(bt)]
    kd = np.concatenate([np.full((n[0], 3), 0.5), np.zeros((n[1] + n[2], 3))])
    ke = np.concatenate([np.zeros((n[0], 3)), np.full((n[1], 3), 8.0), np.tile([6.0, 2.0, 2.0], (n[2], 1))])
    meshes = np.repeat([0, 1, 2], n)
    return tpde.Scene(pos, tri, kd=kd, ke=ke, meshes=meshes, mesh_names=["floor", "lampA", "lampB"], name="two-lamps")


def test_light_groups_add_up_and_relight_scales_them(tmp_path):
    r = tpde.solve(two_lamps(), photons=20000, device="cpu", groups="emitters")
    g = r.groups
    assert list(g) == ["lampA", "lampB"]
    assert r.stats["light_groups"] == ["lampA", "lampB"]
    np.testing.assert_allclose(g["lampA"].irradiance + g["lampB"].irradiance, r.irradiance, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(g["lampA"].radiosity + g["lampB"].radiosity, r.radiosity, rtol=1e-9, atol=1e-12)
    assert g["lampA"].irradiance.max() > 0 and g["lampB"].irradiance.max() > 0
    off = r.relight(scale={"lampB": 0}, tint={"lampA": (1, 0.5, 0.25)})
    np.testing.assert_allclose(off.irradiance, g["lampA"].irradiance * [1, 0.5, 0.25], rtol=1e-12, atol=0)
    assert r.irradiance.max() > off.irradiance.max()  # the original is left as it was
    with pytest.raises(ValueError, match="'lampC' is no light group of the result; it has lampA, lampB"):
        r.relight(scale={"lampC": 2})
    with pytest.raises(ValueError, match="must be finite"):
        r.relight(scale={"lampA": -1})
    # Saved and read back, the groups are there to re-mix.
    r.save(tmp_path / "r.ply")
    back = tpde.load_result(tmp_path / "r.ply")
    assert list(back.groups) == ["lampA", "lampB"]
    np.testing.assert_allclose(back.groups["lampB"].irradiance, g["lampB"].irradiance, rtol=1e-6, atol=1e-9)
    assert tpde.solve(two_lamps(), photons=2000, device="cpu").groups == {}


def test_spherical_harmonics_hold_e_and_the_incident_direction(tmp_path):
    r = tpde.solve(two_lamps(), photons=20000, device="cpu", sh=True)
    sh = r.sh
    assert sh.shape == (len(r.irradiance), 4, 3)
    np.testing.assert_array_equal(sh[:, 0], r.irradiance)  # L0 is E
    l1 = np.linalg.norm(sh[:, 1:4], axis=1)  # per channel
    assert np.all(l1 <= sh[:, 0] * (1 + 1e-9) + 1e-300)
    # The lamps hang above the floor: its light arrives from above (+z is coefficient 2).
    floor = (np.abs(r.positions[:, 2]) < 1e-6) & (r.irradiance[:, 0] > 0)
    assert floor.sum() > 10
    assert np.all(sh[floor, 2, 0] > 0.5 * sh[floor, 0, 0])
    r.save(tmp_path / "r.ply")
    np.testing.assert_allclose(tpde.load_result(tmp_path / "r.ply").sh, sh, rtol=1e-6, atol=1e-9)
    plain = tpde.solve(two_lamps(), photons=2000, device="cpu")
    assert plain.sh.shape == (0, 4, 3)
    assert tpde.render(r, quantity="direction", size=(32, 24)).shape == (24, 32, 3)
    with pytest.raises(ValueError, match="direction needs a result solved with --sh"):
        tpde.render(plain, quantity="direction", size=(32, 24))
