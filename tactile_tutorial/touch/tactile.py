"""From ``data.sensordata`` to the tactile observation a policy sees.

``TactileReader`` finds a pad's touch sensors by name in a compiled model and returns them as a
``(rows, cols)`` force image (newtons). On top of that image, the paper's *downsampled tactile observation*
keeps every ``stride``-th taxel in each direction (uniformly spaced sampling): a policy trained on a sparse,
evenly spread subset of taxels does not depend on one sensor's exact layout, which is the paper's argument
for sim-to-real transfer. ``transform`` turns forces into the raw, binary or log readings that
Gymnasium-Robotics' touch hands also offer, and ``add_sensor_noise`` models a real skin's noise.
"""
from __future__ import annotations

import mujoco
import numpy as np

from tactile_tutorial.checks import (check_array, check_choice, check_instance, check_model_data, check_name,
                                     check_number, check_rng, shown)
from tactile_tutorial.touch.pads import force_sensor_name, touch_sensor_name

TRANSFORMS = ("raw", "binary", "log")


class TactileReader:
    """Read one pad's touch sensors as a ``(rows, cols)`` image, row-major as the pad builder names them."""

    def __init__(self, model: mujoco.MjModel, pad: str = "pad", rows: int | None = None,
                 cols: int | None = None):
        check_instance("TactileReader: model", model, mujoco.MjModel, "a compiled mujoco.MjModel")
        check_name("TactileReader: pad", pad)
        if (rows is None) != (cols is None):
            raise ValueError(f"TactileReader: rows={rows!r}, cols={cols!r} are invalid: allowed: both (the pad's "
                             "shape) or neither (read from the model)")
        if rows is None:
            rows, cols = self._infer_shape(model, pad)
        for name, value in (("rows", rows), ("cols", cols)):
            check_number(f"TactileReader: {name}", value, low=1, integer=True)
        self.pad, self.rows, self.cols = pad, rows, cols
        # what read() compares a data's arrays with (cheap: it runs per pad per step); check_model_data says how
        # a data of another model differs
        self._model, self._sizes = model, (model.nq, model.nbody, model.nsensordata)
        # a touch readout is one number per taxel; a force readout three (shear x, shear y, axial) per taxel
        self.readout, name = _readout(model, pad)
        adr = []
        for i, j in np.ndindex(rows, cols):
            sid = _sensor_id(model, name(pad, i, j))
            if sid < 0:
                raise ValueError(f"TactileReader: pad={pad!r} has no touch or force sensor "
                                 f"{name(pad, i, j)!r} for shape ({rows}, {cols}); "
                                 f"pads in this model: {pad_names(model)}")
            adr.append(model.sensor_adr[sid])
        adr = np.asarray(adr)
        self._adr = adr if self.readout == "touch" else adr + 2
        self._shear = None if self.readout == "touch" else np.stack([adr, adr + 1], axis=-1)

    @staticmethod
    def _infer_shape(model, pad):
        name = _readout(model, pad)[1]
        rows = cols = 0
        while _sensor_id(model, name(pad, rows, 0)) >= 0:
            rows += 1
        while _sensor_id(model, name(pad, 0, cols)) >= 0:
            cols += 1
        if rows == 0:
            raise ValueError(f"TactileReader: pad={pad!r} is not in the model; pads in this model: "
                             f"{pad_names(model)}")
        return rows, cols

    @property
    def shape(self) -> tuple[int, int]:
        return (self.rows, self.cols)

    def read(self, data: mujoco.MjData) -> np.ndarray:
        """The pad's normal forces (N) as a ``(rows, cols)`` array, a copy. A force readout's axial force is
        clipped at zero (a taxel hanging under its own weight reads no touch). ``data`` is an ``MjData`` of the
        model the reader was built from (``ValueError`` for another model's, ``TypeError`` for anything else)."""
        self._check_data("read", data)
        image = data.sensordata[self._adr].reshape(self.rows, self.cols)
        return image.copy() if self.readout == "touch" else np.maximum(image, 0.0)

    def read_shear(self, data: mujoco.MjData) -> np.ndarray | None:
        """``(rows, cols, 2)``: the shear force on each taxel along the pad's x and y (N; the taxel's frame, which
        is the pad's on a flat pad), or None for a touch readout (it has no shear)."""
        self._check_data("read_shear", data)
        if self._shear is None:
            return None
        return -data.sensordata[self._shear].reshape(self.rows, self.cols, 2)

    def _check_data(self, method: str, data) -> None:
        """Raise unless ``data`` is an ``MjData`` of this reader's model (by its sizes; another model's data
        would be read at this model's sensor addresses, a silently wrong image)."""
        if type(data) is not mujoco.MjData or (data.qpos.size, data.xpos.shape[0],
                                               data.sensordata.size) != self._sizes:
            check_model_data(f"TactileReader({self.pad!r}).{method}", self._model, data)


def _sensor_id(model: mujoco.MjModel, name: str) -> int:
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)


def _readout(model: mujoco.MjModel, pad: str) -> tuple[str, object]:
    """``("touch", touch_sensor_name)`` for a pad of touch sensors, else ``("force", force_sensor_name)``."""
    if _sensor_id(model, touch_sensor_name(pad, 0, 0)) >= 0:
        return "touch", touch_sensor_name
    return "force", force_sensor_name


def pad_names(model: mujoco.MjModel) -> list[str]:
    """Names of all pads built by ``tactile_tutorial.touch.pads`` in a compiled model."""
    names = []
    for sid in range(model.nsensor):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SENSOR, sid) or ""
        for suffix in ("_taxel_0_0_touch", "_taxel_0_0_force"):
            if name.endswith(suffix):
                names.append(name[: -len(suffix)])
    return names


def check_stride(shape: tuple[int, int], stride: int) -> None:
    """Raise ``ValueError`` unless ``stride`` samples both edges of a pad of this shape evenly.

    A stride is valid when it divides ``rows - 1`` and ``cols - 1``, so the kept taxels are evenly spaced
    from one edge of the pad to the other (for a 5x5 pad: strides 1, 2 and 4; for 3x3: 1 and 2).
    """
    rows, cols = shape
    if not isinstance(stride, (int, np.integer)) or isinstance(stride, bool) or stride < 1:
        raise ValueError(f"stride={shown(stride)} is invalid: allowed: an integer >= 1")
    spans = [n - 1 for n in (rows, cols) if n > 1]
    if any(span % stride for span in spans):
        valid = [s for s in range(1, max(spans, default=1) + 1) if all(span % s == 0 for span in spans)]
        raise ValueError(f"stride={stride} does not divide the pad {rows}x{cols} evenly (rows-1={rows - 1}, "
                         f"cols-1={cols - 1}); allowed strides for this pad: {valid}")


def downsample(image: np.ndarray, stride: int) -> np.ndarray:
    """The paper's downsampled observation: every ``stride``-th taxel in each direction, edges included."""
    image = np.asarray(image)
    if image.ndim < 2 or image.dtype.kind not in "biuf":
        raise ValueError(f"downsample: image of shape {image.shape} and dtype {image.dtype} is invalid: allowed: "
                         "an array of numbers of at least 2 dimensions (..., rows, cols)")
    check_stride(image.shape[-2:], stride)
    return image[..., ::stride, ::stride]


def transform(image: np.ndarray, kind: str = "raw", threshold: float = 1e-3, scale: float = 0.1) -> np.ndarray:
    """Turn forces (N) into readings.

    - ``"raw"``: the forces themselves.
    - ``"binary"``: 1 where the force exceeds ``threshold`` (N), else 0: contact or not.
    - ``"log"``: ``log1p(F / scale)``: keeps light touches visible beside hard presses.
    """
    check_choice("transform: kind", kind, TRANSFORMS)
    try:
        image = np.asarray(image, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"transform: image={shown(image)} is invalid: allowed: an array of forces (N)") from None
    if kind == "raw":
        return image.copy()
    if kind == "binary":
        check_number("transform: threshold", threshold)
        return (image > threshold).astype(float)
    check_number("transform: scale", scale, low=0, low_open=True)
    return np.log1p(np.maximum(image, 0.0) / scale)


def add_sensor_noise(image: np.ndarray, rng: np.random.Generator, std: float = 0.01,
                     relative: float = 0.0) -> np.ndarray:
    """Gaussian noise of ``std`` N plus ``relative`` times the force, clipped at zero (a skin reads no pull).

    Pass a seeded ``np.random.default_rng(seed)`` so noisy experiments repeat exactly.
    """
    check_rng("add_sensor_noise: rng", rng)
    check_number("add_sensor_noise: std", std, low=0)
    check_number("add_sensor_noise: relative", relative, low=0)
    image = check_array("add_sensor_noise: image", image, what="forces (N)")
    sigma = std + relative * np.abs(image)
    return np.maximum(image + sigma * rng.standard_normal(image.shape), 0.0)


def force_centroid(image: np.ndarray, pitch: float = 1.0) -> tuple[np.ndarray, float]:
    """Force-weighted centre of the contact (in pad (x, y), units of ``pitch``) and the total force.

    Returns ``(nan, nan), 0`` for an untouched pad. This is where on the pad the object presses: the
    information that proprioception cannot give. ``image`` is a ``(rows, cols)`` array of forces >= 0: a
    touch sensor never reads a negative force, and a negative entry would put the centroid off the pad, so it
    is refused (``ValueError``), as are NaN and inf.
    """
    image = check_array("force_centroid: image", image, ndim=2, low=0.0, what="forces (N)")
    check_number("force_centroid: pitch", pitch, low=0, low_open=True)
    return centroid(image, pitch)


def centroid(image: np.ndarray, pitch: float) -> tuple[np.ndarray, float]:
    """``force_centroid`` without its checks, for callers that read a sensor (``TactileFeatures.contact``)."""
    image = np.asarray(image, dtype=float)
    total = float(image.sum())
    if total <= 0:
        return np.array([np.nan, np.nan]), 0.0
    rows, cols = image.shape
    ys = (np.arange(rows) - (rows - 1) / 2) * pitch
    xs = (np.arange(cols) - (cols - 1) / 2) * pitch
    return np.array([(image.sum(axis=0) * xs).sum() / total, (image.sum(axis=1) * ys).sum() / total]), total
