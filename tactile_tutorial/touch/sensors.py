"""Tactile sensor designs for the hand's fingertips, and the features a policy reads from them.

A *design* says how a fingertip senses touch: what it adds to the fingertip body of an ``MjSpec`` (geoms,
joints, sites, sensors) and how its raw sensor data becomes a ``(rows, cols)`` force image (N). The hand
(``HandConfig.sensor``) builds one per fingertip and the env reads it, so a new design is one new class,
registered by name, with no edit to the hand or the env::

    @register_sensor("total_force")
    class TotalForcePad(TaxelPad):
        '''A taxel pad that reports only its total force, as a 1x1 image.'''
        shape = (1, 1)

        def image(self, forces):
            return forces.sum(keepdims=True).reshape(1, 1)

``SENSORS`` maps names to designs; ``sensor_from_dict`` builds one from JSON (the CLI's ``--env-kwargs``).
``TactileFeatures`` turns images into the observation's readings (the paper's downsampling, then one
``transform``): the env, the baselines, the decoder baseline and the notebooks all read touch through it.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import mujoco
import numpy as np

from tactile_tutorial.checks import check_choice, check_name, check_number, shown
from tactile_tutorial.touch.pads import TaxelPadConfig, add_taxel_pad, taxel_frames
from tactile_tutorial.touch.tactile import TRANSFORMS, TactileReader, centroid, check_stride, downsample, transform

SENSORS: dict[str, type] = {}
"""every registered design by name (``register_sensor``)."""


def register_sensor(name: str):
    """Class decorator: register a design under ``name`` (it then works in ``sensor_from_dict``)."""
    def decorate(cls):
        check_name("register_sensor: name", name)
        if not isinstance(cls, type):
            raise TypeError(f"register_sensor({name!r}) decorates {shown(cls)}: allowed: a class (a sensor design)")
        cls.design = name
        SENSORS[name] = cls
        return cls
    return decorate


@register_sensor("taxel_pad")
@dataclass(frozen=True)
class TaxelPad:
    """The paper's taxels: a grid of sphere taxels on spring-damper slide joints, a touch sensor on each.

    ``config`` is the pad (``tactile_tutorial.touch.pads.TaxelPadConfig``). Subclasses may change ``shape`` and
    ``image`` (how the per-taxel forces become the reported image) and keep the physics.
    """

    config: TaxelPadConfig = field(default_factory=lambda: TaxelPadConfig(rows=3, cols=5, pitch=0.0045))
    """3 rows (along the finger) x 5 columns (across it, along x: the axis whose pose error touch sees
    directly), 4.5 mm apart, so a contact up to ~1 cm off the pad centre is located."""

    def __post_init__(self):
        if not isinstance(self.config, TaxelPadConfig):
            raise ValueError(f"{type(self).__name__}.config={self.config!r} is invalid: allowed: a TaxelPadConfig")

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the image ``read`` returns."""
        return self.config.shape

    @property
    def pitch(self) -> float:
        """distance between neighbouring image cells on the fingertip (m)."""
        return self.config.pitch

    @property
    def footprint(self) -> tuple[float, float]:
        """(width across the finger, height along it) the design covers on the fingertip (m)."""
        return (self.config.cols * self.config.pitch, self.config.rows * self.config.pitch)

    @property
    def skin_radius(self) -> float:
        """how far the sensing surface reaches beyond its geoms' centres (m): the taxel radius."""
        return self.config.size

    def build(self, spec: mujoco.MjSpec, body: mujoco.MjsBody, name: str, pos, quat) -> None:
        """Add the pad named ``name`` to fingertip ``body`` of ``spec``, its outward normal along ``quat``'s z."""
        add_taxel_pad(spec, body, self.config, name=name, pos=pos, quat=quat)

    def reader(self, model: mujoco.MjModel, name: str) -> "SensorReader":
        return SensorReader(self, TactileReader(model, name, *self.config.shape), model, name)

    def image(self, forces: np.ndarray) -> np.ndarray:
        """The reported image from the per-taxel normal forces (N); the identity for the plain pad."""
        return forces


class SensorReader:
    """One built fingertip sensor in a compiled model: ``read(data)`` gives its image, ``taxels`` its
    per-taxel forces (for colouring the render), ``skin_geoms`` the geoms of its sensing surface.

    ``unit`` is what the image measures ("N" for force designs); ``cell_positions()`` where each image cell sits
    on the pad (x, y in its frame, m); ``shear(data)`` the design's tangential channel per cell, or None for a
    design that senses normal force only (the taxel pads)."""

    unit = "N"

    def __init__(self, design, taxels: TactileReader, model: mujoco.MjModel, name: str):
        self.design, self.taxels, self.name = design, taxels, name
        self.skin_geoms = np.array([g for g in range(model.ngeom)     # what can touch: not the backing plate
                                    if model.body(model.geom_bodyid[g]).name.startswith(name)
                                    and (model.geom_contype[g] or model.geom_conaffinity[g])])

    def read(self, data: mujoco.MjData) -> np.ndarray:
        """The design's image (N), a ``design.shape`` array."""
        return self.design.image(self.taxels.read(data))

    def cell_positions(self) -> np.ndarray:
        """``(rows, cols, 2)``: each cell's x, y on the pad (m, the pad's frame; on a curved pad the projection
        of the taxel's base onto the pad's plane)."""
        return taxel_frames(self.design.config)[0][..., :2]

    def shear(self, data: mujoco.MjData) -> np.ndarray | None:
        """Tangential readings per cell (N, ``(rows, cols, 2)``) for a force readout, or None: a touch sensor
        reports the normal force only."""
        return self.taxels.read_shear(data)


@register_sensor("mesh_taxel_pad")
@dataclass(frozen=True)
class MeshTaxelPad(TaxelPad):
    """The paper's "mesh-based geometric structure": the same slide-joint taxels with a mesh geom each, a
    rounded-square cap (``pads.taxel_cap_vertices``) that tiles the fingertip more fully than a sphere."""

    config: TaxelPadConfig = field(default_factory=lambda: TaxelPadConfig(rows=3, cols=5, pitch=0.0045, geom="mesh"))


@register_sensor("touch_site_pad")
@dataclass(frozen=True)
class TouchSitePad(TaxelPad):
    """No taxel joints: the same grid of sphere geoms, sites and touch sensors fixed on a rigid plate. It reads
    only where MuJoCo's collision puts contact points, a few per object."""

    config: TaxelPadConfig = field(default_factory=lambda: TaxelPadConfig(rows=3, cols=5, pitch=0.0045, mount="rigid"))


def _rigid_plate(body: mujoco.MjsBody, name: str, pos, quat, footprint, thickness: float, rgba) -> mujoco.MjsBody:
    """A pad body ``name`` under ``body`` holding one colliding box ``<name>_skin`` of ``footprint`` (width,
    height) and ``thickness``, its outer face at the pad's z = thickness (where the taxel tips are on the taxel
    pad), with the taxels' friction and contact softness: the rigid designs' fingertip."""
    pad = body.add_body(name=name, pos=list(pos), quat=list(quat))
    pad.add_geom(name=f"{name}_skin", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0, 0, thickness / 2],
                 size=[*(np.array(footprint) / 2), thickness / 2], mass=0.002, condim=3,
                 friction=[1.0, 0.005, 0.0001], solref=[0.004, 1.0], solimp=[0.9, 0.95, 0.001, 0.5, 2.0], rgba=rgba)
    return pad


@register_sensor("no_sensor")
@dataclass(frozen=True)
class NoSensor:
    """No sensing: a rigid box of the default pad's footprint where the pad would be, colliding as taxels do.
    The baseline of the cost-of-touch table (its image is a single cell that always reads 0)."""

    width: float = 0.0225
    """across the finger (m): the default pad's 5 x 4.5 mm."""
    height: float = 0.0135
    """along the finger (m): 3 x 4.5 mm."""
    thickness: float = 0.003
    """the box's thickness (m): the sphere taxel's 2 x 1.5 mm column."""

    def __post_init__(self):
        for name in ("width", "height", "thickness"):
            check_number(f"NoSensor.{name}", getattr(self, name), low=0, low_open=True)

    shape = (1, 1)

    @property
    def pitch(self) -> float:
        return self.width

    @property
    def footprint(self) -> tuple[float, float]:
        return (self.width, self.height)

    @property
    def skin_radius(self) -> float:
        return self.thickness / 2

    def build(self, spec: mujoco.MjSpec, body: mujoco.MjsBody, name: str, pos, quat) -> None:
        _rigid_plate(body, name, pos, quat, self.footprint, self.thickness, rgba=[0.5, 0.5, 0.55, 1])

    def reader(self, model: mujoco.MjModel, name: str) -> "NoSensorReader":
        return NoSensorReader(model, name)


class NoSensorReader:
    """``NoSensor``'s reader: a 1x1 image of 0, no shear."""

    unit, taxels = "N", None

    def __init__(self, model: mujoco.MjModel, name: str):
        self.name = name
        self.skin_geoms = np.array([model.geom(f"{name}_skin").id])

    def read(self, data: mujoco.MjData) -> np.ndarray:
        return np.zeros((1, 1))

    def cell_positions(self) -> np.ndarray:
        return np.zeros((1, 1, 2))

    def shear(self, data: mujoco.MjData) -> None:
        return None


@dataclass(frozen=True)
class _RigidGrid:
    """What MuJoCo's own grid sensors share: a rigid plate (one collision box of the footprint) and a
    ``rows x cols`` grid of cells over it, ``pitch`` apart (rows along the pad's y, columns along x)."""

    rows: int = 3
    cols: int = 5
    pitch: float = 0.0045
    thickness: float = 0.003
    """the plate's thickness (m): the sphere taxel's 2 x 1.5 mm column."""

    def __post_init__(self):
        cls = type(self).__name__
        for name in ("rows", "cols"):
            check_number(f"{cls}.{name}", getattr(self, name), low=1, integer=True)
        for name in ("pitch", "thickness"):
            check_number(f"{cls}.{name}", getattr(self, name), low=0, low_open=True)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.rows, self.cols)

    @property
    def footprint(self) -> tuple[float, float]:
        return (self.cols * self.pitch, self.rows * self.pitch)

    @property
    def skin_radius(self) -> float:
        return self.thickness / 2

    def cell_positions(self) -> np.ndarray:
        xs = (np.arange(self.cols) - (self.cols - 1) / 2) * self.pitch
        ys = (np.arange(self.rows) - (self.rows - 1) / 2) * self.pitch
        return np.stack(np.meshgrid(xs, ys), axis=-1)

    def _plate(self, body: mujoco.MjsBody, name: str, pos, quat) -> mujoco.MjsBody:
        return _rigid_plate(body, name, pos, quat, self.footprint, self.thickness, rgba=[0.85, 0.85, 0.9, 1])


class _GridReader:
    """The reader of a ``_RigidGrid`` design: one sensor's data, reshaped by the design's ``split``."""

    taxels = None

    def __init__(self, design, model: mujoco.MjModel, name: str, unit: str):
        self.design, self.name, self.unit = design, name, unit
        sensor = model.sensor(f"{name}_grid")
        self._adr, self._dim = sensor.adr[0], sensor.dim[0]
        self.skin_geoms = np.array([model.geom(f"{name}_skin").id])

    def _data(self, data: mujoco.MjData) -> np.ndarray:
        return data.sensordata[self._adr:self._adr + self._dim]

    def read(self, data: mujoco.MjData) -> np.ndarray:
        return self.design.split(self._data(data))[0]

    def shear(self, data: mujoco.MjData) -> np.ndarray:
        return self.design.split(self._data(data))[1]

    def cell_positions(self) -> np.ndarray:
        return self.design.cell_positions()


@register_sensor("touch_grid")
@dataclass(frozen=True)
class TouchGridPad(_RigidGrid):
    """MuJoCo's ``touch_grid`` sensor plugin on a rigid plate: every contact of the fingertip is binned by the
    direction in which a site ``view_height`` above the plate sees it; a cell reports the contact forces in it
    (normal and two tangential, N). Cells are angular, spanning the footprint (plus 5 %) at the plate."""

    view_height: float = 0.01
    """how far above the plate's face the plugin's site looks down from (m)."""

    def __post_init__(self):
        super().__post_init__()
        check_number("TouchGridPad.view_height", self.view_height, low=0, low_open=True)

    def build(self, spec: mujoco.MjSpec, body: mujoco.MjsBody, name: str, pos, quat) -> None:
        pad = self._plate(body, name, pos, quat)
        pad.add_site(name=f"{name}_view", pos=[0, 0, self.thickness + self.view_height])   # looks along -z
        plugin = "mujoco.sensor.touch_grid"
        if not any(p.plugin_name == plugin for p in spec.plugins):
            spec.activate_plugin(plugin)
        fov = [1.05 * np.degrees(np.arctan(half / self.view_height)) for half in np.array(self.footprint) / 2]
        instance = spec.add_plugin(name=f"{name}_touch_grid", plugin_name=plugin, active=True)
        instance.config = {"nchannel": "3", "size": f"{self.cols} {self.rows}", "fov": f"{fov[0]} {fov[1]}",
                           "gamma": "0"}
        sensor = spec.add_sensor(name=f"{name}_grid", type=mujoco.mjtSensor.mjSENS_PLUGIN,
                                 objtype=mujoco.mjtObj.mjOBJ_SITE, objname=f"{name}_view")
        sensor.plugin = instance
        sensor.plugin.name, sensor.plugin.plugin_name = f"{name}_touch_grid", plugin

    def reader(self, model: mujoco.MjModel, name: str) -> _GridReader:
        return _GridReader(self, model, name, "N")

    def split(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(normal image, shear) from the plugin's channel-major output. It reports the force *on* the sensor in
        the site's axes, so a press reads negative along z: the image is its negation, clipped at 0; the shear
        (along the pad's x and y) is the force the object drags the pad with, as the force readout's."""
        channels = np.asarray(values).reshape(3, self.rows, self.cols)
        return np.maximum(-channels[0], 0.0), np.moveaxis(channels[1:], 0, -1)


@register_sensor("tactile_sensor")
@dataclass(frozen=True)
class NativeTactilePad(_RigidGrid):
    """MuJoCo's native ``tactile`` sensor (``mjSENS_TACTILE``) on a rigid plate: the vertices of a sensing mesh
    (one per cell, on the plate's face) are its taxels, and each reports how deep it sits inside the geom it
    touches (reported here in mm) and the slip speed along the pad's x and y (m/s). Depth is geometry, not
    force: MuJoCo's soft contact sinks by force over effective mass (through ``solref``/``solimp``), so under
    gravity alone any mass sinks by the same depth (notebook 09, ``benchmarks/native_tactile.py``)."""

    def build(self, spec: mujoco.MjSpec, body: mujoco.MjsBody, name: str, pos, quat) -> None:
        pad = self._plate(body, name, pos, quat)
        cells = self.cell_positions().reshape(-1, 2)
        mesh = spec.add_mesh(name=f"{name}_taxels")
        mesh.uservert = np.c_[cells, np.zeros(len(cells))].ravel().tolist()
        mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
        # one frame per vertex, [normal, tangent 1, tangent 2] = [z, x, y], so the slips are along x and y
        mesh.usernormal = np.tile([0, 0, 1, 1, 0, 0, 0, 1, 0], len(cells)).astype(float).tolist()
        grid = np.arange(len(cells)).reshape(self.rows, self.cols)
        faces = []
        for i, j in np.ndindex(max(self.rows - 1, 1), max(self.cols - 1, 1)):
            if self.rows > 1 and self.cols > 1:
                a, b, c, d = grid[i, j], grid[i, j + 1], grid[i + 1, j], grid[i + 1, j + 1]
                faces += [a, b, c, d, c, b]
        mesh.userface = faces
        pad.add_geom(name=f"{name}_taxel_mesh", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"{name}_taxels",
                     pos=[0, 0, self.thickness], contype=0, conaffinity=0, density=0, group=3)
        spec.add_sensor(name=f"{name}_grid", type=mujoco.mjtSensor.mjSENS_TACTILE, objtype=mujoco.mjtObj.mjOBJ_MESH,
                        objname=f"{name}_taxels", reftype=mujoco.mjtObj.mjOBJ_GEOM, refname=f"{name}_taxel_mesh")

    def reader(self, model: mujoco.MjModel, name: str) -> _GridReader:
        return _GridReader(self, model, name, "mm")

    def split(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(depth image in mm, slip speeds (rows, cols, 2) in m/s) from the sensor's channel-major output."""
        channels = np.asarray(values).reshape(3, self.rows, self.cols)
        return 1000.0 * channels[0], np.moveaxis(channels[1:], 0, -1)


DESIGN_VARIANTS: dict[str, dict] = {
    "sphere taxels (shipped)": {"design": "taxel_pad"},
    "mesh taxels (the paper's)": {"design": "mesh_taxel_pad"},
    "mesh taxels, curved fingertip": {"design": "mesh_taxel_pad", "surface": "cylinder"},
    "sphere taxels, force readout": {"design": "taxel_pad", "readout": "force"},
    "touch sites on a rigid pad": {"design": "touch_site_pad"},
    "touch_grid plugin": {"design": "touch_grid"},
    "native tactile sensor": {"design": "tactile_sensor"},
    "no sensing": {"design": "no_sensor"},
}
"""the designs notebook 09 and ``benchmarks/sensor_designs.py`` compare, by label, as ``sensor_from_dict`` input
(``HandConfig(sensor=...)``, the CLI's ``--env-kwargs '{"hand": {"sensor": ...}}'``)."""


def sensor_from_dict(value) -> object:
    """A design from JSON: ``{"design": "taxel_pad", "rows": 4, "cols": 5, ...}`` (the pad's fields)."""
    if not isinstance(value, dict):
        return value
    value = dict(value)
    name = value.pop("design", "taxel_pad")
    if not isinstance(name, str) or name not in SENSORS:
        raise ValueError(f"sensor design={shown(name)} is unknown: allowed: {sorted(SENSORS)}")
    cls = SENSORS[name]
    if not dataclasses.is_dataclass(cls):
        raise ValueError(f"sensor design={name!r} is registered but is not a dataclass, so a dict cannot build it: "
                         "allowed: build it in Python (HandConfig(sensor=...)), or make it a dataclass")
    on_pad = isinstance(getattr(cls(), "config", None), TaxelPadConfig)   # a taxel pad: the dict holds its pad's fields
    fields = {f.name for f in dataclasses.fields(TaxelPadConfig if on_pad else cls)}
    unknown = sorted(set(value) - fields)
    if unknown:
        raise ValueError(f"sensor {value!r} is invalid: unknown fields {unknown}; allowed: {sorted(fields)}")
    value = {k: tuple(v) if isinstance(v, list) else v for k, v in value.items()}
    if on_pad:
        return cls(dataclasses.replace(cls().config, **value))  # the design's own defaults, then the dict's
    return cls(**value)


@dataclass(frozen=True)
class TactileFeatures:
    """From force images to the observation's readings: the paper's downsampling, then ``transform``.

    The default, ``log1p(F / 0.1 N)``, keeps a light touch visible beside a hard press and is of order one.
    """

    stride: int = 1
    """keep every ``stride``-th taxel in each direction (``tactile.downsample``); the shipped runs use 1."""
    kind: str = "log"
    """``tactile.transform`` kind: "raw", "binary" or "log"."""
    scale: float = 0.1
    """the log transform's force scale (N)."""

    def __post_init__(self):
        check_number("TactileFeatures.stride", self.stride, low=1, integer=True)
        check_choice("TactileFeatures.kind", self.kind, TRANSFORMS)
        check_number("TactileFeatures.scale", self.scale, low=0, low_open=True)

    def size(self, shape: tuple[int, int]) -> int:
        """Readings per pad of this image shape (raises if the stride does not fit the pad)."""
        check_stride(shape, self.stride)
        return len(np.zeros(shape)[::self.stride, ::self.stride].ravel())

    def reading(self, value):
        """``transform`` with this kind and scale: forces (N) or a total force in, readings out."""
        return transform(value, self.kind, scale=self.scale)

    def taxels(self, forces: np.ndarray) -> np.ndarray:
        """The readings of every pad, flattened: ``(n_pads, rows, cols)`` forces in, ``n_pads * size`` out."""
        return self.reading(downsample(forces, self.stride).reshape(-1))

    def contact(self, forces: np.ndarray) -> np.ndarray:
        """Per pad, where it is pressed and how hard: force centroid (x, y in pitches; 0 when untouched) and
        the reading of its total force, flattened: ``3 * n_pads`` numbers."""
        out = []
        for image in forces:
            centre, total = centroid(image, pitch=1.0)
            out.extend([*np.nan_to_num(centre), self.reading(np.array(total))])
        return np.asarray(out, dtype=float)
