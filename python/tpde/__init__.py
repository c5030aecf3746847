"""tpde: radiosity of diffuse scenes by density estimation on the tangent plane (tpde-cl's library).

    import tpde
    scene = tpde.load("scenes/cornell-box.obj")              # OBJ + MTL, glTF 2.0
    result = tpde.solve(scene, photons=1_000_000, seed=1)    # the settings of tpde-cl's flags
    result.irradiance                                        # (vertices, 3) float64, W/m^2 per channel
    result.save("cornell-box.ply")                           # .ply, .glb or .gltf, as tpde-cl writes them
    image = tpde.render(result, size=(640, 480))             # (480, 640, 3) uint8, sRGB

Solve settings are tpde-cl's flags with underscores for dashes (`max_edge=0.05` is `--max-edge
0.05`, `no_contact_split=True` is `--no-contact-split`): the same ranges, defaults and messages,
read by the same definitions. Bad files and settings raise ValueError with tpde-cl's message; the
solve runs without the GIL, and Ctrl-C (or an exception in `progress`) stops it.

Per-vertex arrays are read-only numpy arrays over the result's own memory (memoryviews where
numpy is not installed).
"""

import json as _json

from . import _native

__version__ = _native.__version__
__all__ = ["Scene", "Result", "Group", "load", "solve", "render", "load_result"]

try:
    import numpy as _np
except ImportError:  # the module works without numpy; arrays are then memoryviews
    _np = None


def _array(view):
    return _np.asarray(view) if _np is not None else memoryview(view)


class Scene:
    """A scene to solve: from a file (tpde.load) or from arrays.

    Scene(positions, triangles, kd=0.5, ke=0, transmit=0, normals=None, meshes=None,
          mesh_names=None, material_names=None, materials_on="auto", name="arrays")

    positions: (V, 3) world coordinates; triangles: (F, 3) vertex indices, counter-clockwise seen
    from the front (emitters emit along that normal). kd (diffuse reflectance, 0..1), ke (emitted
    radiance, W/(m^2 sr)) and transmit (thin glass's straight-through fraction) are each one value,
    an RGB triple, an (F, 3) array per face or a (V, 3) array per vertex; a face takes the mean of
    its corners' values, as the solve's materials are per face. `materials_on` says "face" or
    "vertex" where F == V makes the shape ambiguous. normals: (V, 3), else the crease rule;
    meshes: (F,) mesh index per face, named by mesh_names.
    """

    def __init__(self, positions, triangles, kd=0.5, ke=0.0, transmit=0.0, normals=None, meshes=None,
                 mesh_names=None, material_names=None, materials_on="auto", name="arrays"):
        if _np is None:
            raise ImportError("tpde.Scene from arrays needs numpy (Debian: python3-numpy)")
        pos = _np.asarray(positions, dtype=_np.float64)
        tri = _np.asarray(triangles)
        if pos.ndim != 2 or pos.shape[1] != 3:
            raise ValueError(f"{name}: positions must be an array of shape (vertices, 3), got {pos.shape}")
        if tri.ndim != 2 or tri.shape[1] != 3:
            raise ValueError(f"{name}: triangles must be an array of shape (triangles, 3), got {tri.shape}")
        if tri.size and (not _np.issubdtype(tri.dtype, _np.integer) or tri.min() < 0 or tri.max() >= 2**32):
            raise ValueError(f"{name}: triangles must hold vertex indices from 0 to {len(pos) - 1}")
        tri = tri.astype(_np.uint32)
        f, v = len(tri), len(pos)
        per_face = [self._per_face(name, key, value, tri, f, v, materials_on)
                    for key, value in (("kd", kd), ("ke", ke), ("transmit", transmit))]
        table = _np.concatenate(per_face, axis=1).astype(_np.float32)
        unique, material_of = _np.unique(table, axis=0, return_inverse=True)
        materials = [list(map(float, row)) for row in unique]
        if material_names is not None and len(material_names) != len(materials):
            raise ValueError(f"{name}: material_names names {len(material_names)} materials; the values make {len(materials)}")
        mesh_of = [] if meshes is None else _np.asarray(meshes, dtype=_np.int64).reshape(-1)
        if len(mesh_of) and (mesh_of.min() < 0 or len(mesh_of) != f):
            raise ValueError(f"{name}: meshes must give each of the {f} triangles a mesh index from 0")
        nrm = [] if normals is None else _np.asarray(normals, dtype=_np.float64)
        if len(nrm) and nrm.shape != pos.shape:
            raise ValueError(f"{name}: normals must have the shape of positions {pos.shape}, got {nrm.shape}")
        self._native = _native.make_scene(
            name, pos.reshape(-1).tolist(), tri.reshape(-1).tolist(), materials, list(material_names or []),
            material_of.reshape(-1).astype(_np.uint32).tolist(), [int(m) for m in mesh_of], list(mesh_names or []),
            nrm.reshape(-1).tolist() if len(nrm) else [])

    @staticmethod
    def _per_face(name, key, value, tri, f, v, materials_on):
        a = _np.asarray(value, dtype=_np.float64)
        if a.ndim == 0:
            return _np.full((f, 3), float(a))
        if a.shape == (3,):
            return _np.tile(a, (f, 1))
        if a.ndim == 2 and a.shape[1] in (1, 3) and len(a) in (f, v):
            a = _np.repeat(a, 3, axis=1) if a.shape[1] == 1 else a
            on = materials_on
            if on == "auto":
                if f == v:
                    raise ValueError(f"{name}: {key} has one row per face and per vertex alike: "
                                     "say materials_on='face' or 'vertex'")
                on = "face" if len(a) == f else "vertex"
            if on == "face" and len(a) == f:
                return a
            if on == "vertex" and len(a) == v:
                return a[tri].mean(axis=1)
        raise ValueError(f"{name}: {key} must be one value, an RGB triple, or one per face ({f}, 3) or per "
                         f"vertex ({v}, 3); got shape {a.shape}")

    @classmethod
    def _wrap(cls, native):
        s = cls.__new__(cls)
        s._native = native
        return s

    warnings = property(lambda self: list(self._native.warnings), doc="What the loader reinterpreted, a line each")
    path = property(lambda self: self._native.path)
    materials = property(lambda self: list(self._native.materials), doc="Material names")
    meshes = property(lambda self: list(self._native.meshes), doc="Mesh names")
    triangle_count = property(lambda self: self._native.triangle_count)
    emitter_count = property(lambda self: self._native.emitter_count, doc="Emitting triangles")

    def __repr__(self):
        return (f"tpde.Scene({self.path!r}: {self.triangle_count} triangles, {len(self.meshes)} meshes, "
                f"{len(self.materials)} materials, {self.emitter_count} emitting triangles)")


class Result:
    """A solve's result, or a saved one (tpde.load_result): per sample vertex, both sides.

    The front is the side the vertex normal points to; *_back are zero where the back was not
    estimated (two_sided == 0). Units: W/m^2 per channel, scene units.
    """

    def __init__(self, native):
        self._native = native
        self._positions = None

    @property
    def positions(self):
        """(V, 3) float64 world coordinates (computed once: the solution holds them relative to the scene's centre)"""
        if self._positions is None:
            self._positions = _array(self._native.positions)
        return self._positions

    normals = property(lambda self: _array(self._native.normals), doc="(V, 3) float32 unit normals")
    triangles = property(lambda self: _array(self._native.triangles), doc="(F, 3) uint32, counter-clockwise")
    irradiance = property(lambda self: _array(self._native.irradiance), doc="(V, 3) E, front side")
    irradiance_back = property(lambda self: _array(self._native.irradiance_back))
    radiosity = property(lambda self: _array(self._native.radiosity), doc="(V, 3) B = pi Le + rho E")
    radiosity_back = property(lambda self: _array(self._native.radiosity_back))
    stderr = property(lambda self: _array(self._native.irradiance_stderr), doc="(V, 3) standard error of E")
    stderr_back = property(lambda self: _array(self._native.irradiance_stderr_back))
    bias = property(lambda self: _array(self._native.irradiance_bias), doc="(V, 3) the disc's smoothing bias of E (signed)")
    bias_back = property(lambda self: _array(self._native.irradiance_bias_back))
    irradiance_direct = property(lambda self: _array(self._native.irradiance_direct),
                                 doc="(V, 3) the shadow rays' part of E (empty with direct='photons')")
    irradiance_direct_back = property(lambda self: _array(self._native.irradiance_direct_back))
    sh = property(lambda self: _array(self._native.sh),
                  doc="(V, 4, 3) L1 spherical harmonics of the incident light, front (sh=True; else empty): "
                      "[:, 0] is E, [:, 1:4] the y, z, x components of the irradiance-weighted incident direction")
    sh_back = property(lambda self: _array(self._native.sh_back))
    hits = property(lambda self: _array(self._native.hits), doc="(V,) crossings counted, front")
    hits_back = property(lambda self: _array(self._native.hits_back))
    disc_area = property(lambda self: _array(self._native.disc_area), doc="(V,) area each sum was divided by")
    disc_area_back = property(lambda self: _array(self._native.disc_area_back))
    disc_radius = property(lambda self: _array(self._native.disc_radius), doc="(V,) disc radius")
    two_sided = property(lambda self: _array(self._native.two_sided), doc="(V,) 1 where the back was estimated")
    material = property(lambda self: _array(self._native.material), doc="(V,) material index")
    mesh = property(lambda self: _array(self._native.mesh), doc="(V,) mesh index")
    warnings = property(lambda self: list(self._native.warnings))

    @property
    def groups(self):
        """The light groups of a solve with groups=... (or a saved result of one), by name, in their
        order: each a Group, whose parts add up to the total ({} without groups)."""
        return {name: Group(self._native, k, name) for k, name in enumerate(self._native.group_names)}

    def relight(self, scale=None, tint=None):
        """A new Result with the light groups re-mixed, without solving: scale={"sun": 0.5} multiplies
        a group's light by a number, tint={"lamp": (1, 0.6, 0.3)} by a colour. The total is the
        groups' sum; a standard error adds in quadrature; the smoothing bias is left out.
        An unknown group raises ValueError naming the groups there are."""
        factors = [(str(n), (float(k),) * 3) for n, k in (scale or {}).items()]
        for n, rgb in (tint or {}).items():
            r, g, b = (float(x) for x in rgb)
            factors.append((str(n), (r, g, b)))
        for n, k in factors:
            if not all(x >= 0 and x <= 1e30 for x in k):
                raise ValueError(f"the factors of '{n}' must be finite and from 0 to 1e30, got {k}")
        return Result(_native.relight(self._native, factors))

    @property
    def stats(self):
        """The run's statistics: the document tpde-cl --stats writes, as a dict."""
        return _json.loads(self._native.stats_json)

    def save(self, path, ascii=False, exposure=0.0):
        """Writes the result as tpde-cl does, by extension: .ply (binary, or ASCII), .glb or .gltf.
        The file appears complete or not at all. exposure: the vertex colours' (0: automatic)."""
        _native.save(self._native, str(path), bool(ascii), float(exposure))

    def __repr__(self):
        return f"tpde.Result({self._native.irradiance.shape[0]} vertices)"


class Group:
    """One light group's part of a Result: per sample vertex, both sides, W/m^2 per channel."""

    def __init__(self, native, k, name):
        self._native, self._k, self.name = native, k, name

    def _get(self, field):
        return _array(self._native.group_array(self._k, field))

    irradiance = property(lambda self: self._get("irradiance"), doc="(V, 3) the group's E, front side")
    irradiance_back = property(lambda self: self._get("irradiance_back"))
    stderr = property(lambda self: self._get("stderr"), doc="(V, 3) its standard error")
    stderr_back = property(lambda self: self._get("stderr_back"))
    radiosity = property(lambda self: self._get("radiosity"), doc="(V, 3) rho E of the group, plus its own pi Le")
    radiosity_back = property(lambda self: self._get("radiosity_back"))

    def __repr__(self):
        return f"tpde.Group({self.name!r})"


def _text(value):
    if isinstance(value, bool):
        raise TypeError("a flag takes True or False, not a value")
    if isinstance(value, str):
        return value
    if isinstance(value, int) or (_np is not None and isinstance(value, _np.integer)):
        return str(int(value))
    if isinstance(value, float) or (_np is not None and isinstance(value, _np.floating)):
        value = float(value)
        return str(int(value)) if value.is_integer() and abs(value) < 2**63 else repr(value)
    try:
        return ",".join(_text(x) for x in value)
    except TypeError:
        raise TypeError(f"cannot pass {value!r} as a setting") from None


# tpde-cl flags that write or show outputs: Result.save and tpde.render do that here.
_OUTPUT_FLAGS = {"output", "o", "stats", "ascii", "image", "exr_float", "camera", "size", "image_quantity", "quiet",
                 "q", "list_devices", "help", "help_all", "version"}


def _flags(options):
    flags = []
    for key, value in options.items():
        if key in _OUTPUT_FLAGS:
            raise ValueError(f"--{key.replace('_', '-')}: not a solve setting (Result.save and tpde.render write outputs)")
        if value is None or value is False:
            continue
        flag = "--" + key.replace("_", "-")
        if value is True:
            flags.append(flag)
        elif key == "emit":
            for name, ke in (value.items() if isinstance(value, dict) else value):
                flags += [flag, f"{name}={_text(ke)}"]
        elif key == "sun" and not isinstance(value, str):
            direction, irradiance = value
            flags += [flag, f"{_text(direction)}:{_text(irradiance)}"]
        else:
            flags += [flag, _text(value)]
    return flags


def load(path):
    """Loads an OBJ (with its MTL) or a glTF 2.0 scene (.gltf, .glb). Bad files raise ValueError
    naming the file and line; what the loader reinterpreted is in Scene.warnings."""
    return Scene._wrap(_native.load(str(path)))


def solve(scene, *, progress=None, verbose=False, **settings):
    """Solves a scene; returns a Result.

    settings: tpde-cl's flags with underscores, e.g. photons=1_000_000, radius=0.05, device="cpu"
    (or "pocl", "opencl:P:D", "auto"), seed=1, target_error=0.02, time_limit=60, refine="none",
    direct="photons", sky=(1, 1, 1), up=(0, 0, 1), sun=((0.3, 1, 0.2), (20, 19, 17)),
    emit={"light": (10, 10, 10)}, no_contact_split=True, threads=4, groups="emitters" (Result.groups,
    Result.relight). Defaults are tpde-cl's.
    progress: called as progress(phase, done, total) on this thread while the solve runs.
    verbose: tpde-cl's progress lines and messages on stderr.
    """
    if not isinstance(scene, Scene):
        raise TypeError("solve takes a tpde.Scene (tpde.load or tpde.Scene)")
    return Result(_native.solve(scene._native, _flags(settings), progress, bool(verbose)))


def _camera_text(camera):
    if camera is None or isinstance(camera, str):
        return camera
    eye, target, up, fov = camera
    return f"{_text(eye)};{_text(target)};{_text(up)};{_text(fov)}"


def render(result, camera=None, size=(640, 480), exposure=0.0, quantity="radiosity", linear=False, progress=None):
    """Renders a result as tpde-cl's --image does; returns (height, width, 3) uint8 sRGB, or float32
    linear radiance times the exposure with linear=True.

    camera: "ex,ey,ez;tx,ty,tz;ux,uy,uz;fov" or (eye, target, up, fov_degrees); None: tpde-cl's
    default. exposure: multiplies radiance B/pi (0: the solve's --exposure, or for a loaded result
    its image's from its own camera, else automatic from what the view sees). quantity:
    "radiosity" (B/pi), "irradiance" (E/pi) or "direction" (of a result solved with sh=True: the
    direction its light comes from, x y z of L1/L0 mapped to [0, 1], exposure 1 unless given).
    """
    width, height = size
    image = _native.render(result._native, _camera_text(camera), int(width), int(height), float(exposure),
                           str(quantity), bool(linear), progress)
    return _array(image)


def load_result(path):
    """Reads a result tpde-cl or Result.save wrote (.ply, .glb, .gltf), for arrays or a new render."""
    return Result(_native.read_result(str(path)))
