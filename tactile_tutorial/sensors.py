"""Tactile sensor designs for the hand's fingertips, and the features a policy reads from them.

A *design* says how a fingertip senses touch: what it adds to the fingertip body of an ``MjSpec`` (geoms,
joints, sites, sensors) and how its raw sensor data becomes a ``(rows, cols)`` force image (N). The hand
(``HandConfig.sensor``) builds one per fingertip and the env reads it, so a new design is one new class,
registered by name, with no edit to the hand or the env:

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
from tactile_tutorial.pads import TaxelPadConfig, add_taxel_pad
from tactile_tutorial.tactile import TRANSFORMS, TactileReader, centroid, check_stride, downsample, transform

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

    ``config`` is the pad (``tactile_tutorial.pads.TaxelPadConfig``). Subclasses may change ``shape`` and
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
    per-taxel forces (for colouring the render), ``skin_geoms`` the geoms of its sensing surface."""

    def __init__(self, design, taxels: TactileReader, model: mujoco.MjModel, name: str):
        self.design, self.taxels, self.name = design, taxels, name
        self.skin_geoms = np.array([g for g in range(model.ngeom)
                                    if model.body(model.geom_bodyid[g]).name.startswith(name)])

    def read(self, data: mujoco.MjData) -> np.ndarray:
        """The design's image (N), a ``design.shape`` array."""
        return self.design.image(self.taxels.read(data))


def sensor_from_dict(value) -> object:
    """A design from JSON: ``{"design": "taxel_pad", "rows": 4, "cols": 5, ...}`` (the pad's fields)."""
    if not isinstance(value, dict):
        return value
    value = dict(value)
    name = value.pop("design", "taxel_pad")
    if not isinstance(name, str) or name not in SENSORS:
        raise ValueError(f"sensor design={shown(name)} is unknown: allowed: {sorted(SENSORS)}")
    cls = SENSORS[name]
    pad_fields = {f.name for f in dataclasses.fields(TaxelPadConfig)}
    unknown = sorted(set(value) - pad_fields)
    if unknown:
        raise ValueError(f"sensor {value!r} is invalid: unknown fields {unknown}; allowed: {sorted(pad_fields)}")
    value = {k: tuple(v) if isinstance(v, list) else v for k, v in value.items()}
    return cls(dataclasses.replace(cls().config, **value))  # the design's own defaults, then the dict's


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
