"""A checkpoint: one folder of tensors, arrays and JSON, written under a temporary name and renamed into
place, so it is one atomic unit; loading it never unpickles anything, so it cannot run code.

    checkpoints/step_000200704/
      policy.pth          the policy's weights (a torch state dict, read with ``weights_only=True``)
      optimizer.pth       Adam's state (for resuming; ``weights_only=True``)
      normalization.npz   observation and return statistics, arrays only (``allow_pickle=False``)
      resume.npz, resume.json, rng.pth   what a resumed run needs to continue exactly (training only)
      manifest.json       the sha256 of every file above, the step, the spaces, the TrainConfig

A checkpoint's *digest* is the sha256 of its manifest: a model card records it, and ``verify`` checks it and
then every file against the manifest before anything is read. A changed byte anywhere is an error that names
the file. SB3's own ``.zip`` (which unpickles entries of its ``data`` file on load) is never read.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tactile_tutorial.extras import require
from tactile_tutorial.learn import records

MANIFEST, POLICY, OPTIMIZER, NORMALIZATION = "manifest.json", "policy.pth", "optimizer.pth", "normalization.npz"
RESUME_ARRAYS, RESUME_JSON, RNG = "resume.npz", "resume.json", "rng.pth"
FORMAT = 1
MAX_WEIGHTS = 256 << 20
"""bytes a converted zip's weights may unpack to (a zip bomb is refused before it is unpacked)."""


class CheckpointError(ValueError):
    """A checkpoint folder is missing, incomplete, changed, or not of this format."""


def step_name(step: int) -> str:
    """The folder name of the checkpoint at ``step`` (zero-padded, so names sort by step)."""
    return f"step_{int(step):09d}"


def _sha256(path: Path) -> str:
    sha = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            sha.update(block)
    return sha.hexdigest()


def digest(folder: str | Path) -> str:
    """The checkpoint's identity: the sha256 of its manifest (which holds every file's sha256)."""
    path = Path(folder) / MANIFEST
    if not path.exists():
        raise CheckpointError(f"{Path(folder)} is not a checkpoint: it holds no {MANIFEST}")
    try:
        return hashlib.sha256(records.read_bounded(path)).hexdigest()
    except ValueError as exc:                    # a device or a huge file where the manifest should be
        raise CheckpointError(str(exc)) from None


@dataclass(frozen=True)
class Normalization:
    """VecNormalize's statistics as arrays; ``normalize_obs`` is SB3's formula, exactly."""

    norm_obs: bool
    norm_reward: bool
    clip_obs: float
    clip_reward: float
    gamma: float
    epsilon: float
    obs_mean: np.ndarray
    obs_var: np.ndarray
    obs_count: float
    ret_mean: np.ndarray
    ret_var: np.ndarray
    ret_count: float
    returns: np.ndarray

    @classmethod
    def of(cls, vecnorm) -> "Normalization":
        """From a VecNormalize (whose observation statistics exist only when it normalises observations; an
        unpickled one has no running returns). Read through ``vars``: a VecNormalize without its envs recurses
        on a missing attribute."""
        v = vars(vecnorm)
        obs = (np.asarray(v["obs_rms"].mean), np.asarray(v["obs_rms"].var), float(v["obs_rms"].count)) \
            if v["norm_obs"] else (np.zeros(0), np.zeros(0), 0.0)
        ret = v["ret_rms"]
        return cls(bool(v["norm_obs"]), bool(v["norm_reward"]), float(v["clip_obs"]), float(v["clip_reward"]),
                   float(v["gamma"]), float(v["epsilon"]), *obs, np.asarray(ret.mean), np.asarray(ret.var),
                   float(ret.count), np.asarray(v.get("returns", np.zeros(0))))

    def restore(self, vecnorm) -> None:
        """Put these statistics into a freshly built VecNormalize (for resuming training)."""
        if self.norm_obs:
            vecnorm.obs_rms.mean, vecnorm.obs_rms.var = self.obs_mean.copy(), self.obs_var.copy()
            vecnorm.obs_rms.count = self.obs_count
        vecnorm.ret_rms.mean, vecnorm.ret_rms.var = self.ret_mean.copy(), self.ret_var.copy()
        vecnorm.ret_rms.count = self.ret_count
        vecnorm.returns = self.returns.copy()

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        if not self.norm_obs:
            return obs
        return np.clip((obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon), -self.clip_obs,
                       self.clip_obs).astype(np.float32)

    def arrays(self) -> dict:
        return {k: np.asarray(getattr(self, k)) for k in self.__dataclass_fields__}

    @classmethod
    def from_arrays(cls, arrays) -> "Normalization":
        kinds = {"norm_obs": bool, "norm_reward": bool, "clip_obs": float, "clip_reward": float, "gamma": float,
                 "epsilon": float, "obs_count": float, "ret_count": float}
        return cls(**{k: kinds[k](arrays[k]) if k in kinds else np.asarray(arrays[k]) for k in cls.__dataclass_fields__})


def write(folder: str | Path, meta: dict, policy_state, optimizer_state=None, normalization: Normalization | None = None,
          resume_arrays: dict | None = None, resume_json: dict | None = None, rng_state=None) -> str:
    """Write a checkpoint into ``folder`` atomically (a temporary sibling, then one rename); returns its digest.

    An existing checkpoint at ``folder`` is replaced only after the new one is complete.
    """
    torch = require("torch", purpose="writing a checkpoint")
    folder = Path(folder)
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = folder.parent / f".{folder.name}.tmp-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    torch.save(policy_state, tmp / POLICY)
    if optimizer_state is not None:
        torch.save(optimizer_state, tmp / OPTIMIZER)
    if normalization is not None:
        np.savez(tmp / NORMALIZATION, **normalization.arrays())
    if resume_arrays is not None:
        np.savez(tmp / RESUME_ARRAYS, **resume_arrays)
    if resume_json is not None:
        (tmp / RESUME_JSON).write_text(json.dumps(resume_json))
    if rng_state is not None:
        torch.save(rng_state, tmp / RNG)
    files = {p.name: _sha256(p) for p in sorted(tmp.iterdir())}
    (tmp / MANIFEST).write_text(json.dumps({"format": FORMAT, **meta, "files": files}, indent=1))
    for path in tmp.iterdir():  # on disk before the rename makes the checkpoint visible
        with open(path, "rb") as f:
            os.fsync(f.fileno())
    if folder.exists():
        old = folder.parent / f".{folder.name}.old-{os.getpid()}"
        os.replace(folder, old)
        os.replace(tmp, folder)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(tmp, folder)
    return digest(folder)


def verify(folder: str | Path, expected_digest: str | None = None) -> dict:
    """Check the manifest against ``expected_digest`` (if given) and every file against the manifest; return
    the manifest. Raises ``CheckpointError`` naming what is wrong; reads nothing else."""
    folder = Path(folder)
    if not folder.is_dir():
        raise CheckpointError(f"checkpoint={str(folder)!r} does not exist or is not a checkpoint folder "
                              f"(a folder holding {MANIFEST})")
    got = digest(folder)
    if expected_digest is not None and got != expected_digest:
        raise CheckpointError(f"{folder / MANIFEST} has sha256 {got[:12]}... but the model card says "
                              f"{expected_digest[:12]}...: the checkpoint changed after it was evaluated")
    try:
        manifest = records.read_json(folder / MANIFEST)
    except ValueError as exc:
        raise CheckpointError(str(exc)) from None
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT or not isinstance(manifest.get("files"), dict):
        raise CheckpointError(f"{folder / MANIFEST} is not a format-{FORMAT} checkpoint manifest")
    try:
        records.check_manifest(manifest, str(folder / MANIFEST))
    except records.RecordError as exc:
        raise CheckpointError(str(exc)) from None
    for name, sha in manifest["files"].items():
        path = folder / name
        if os.sep in name or name.startswith(".") or not path.is_file():
            raise CheckpointError(f"{path} is listed in {folder / MANIFEST} but missing")
        if _sha256(path) != sha:
            raise CheckpointError(f"{path} has changed since the checkpoint was written (its sha256 is not the "
                                  "manifest's)")
    if POLICY not in manifest["files"]:
        raise CheckpointError(f"{folder} holds no {POLICY}")
    return manifest


def _torch_load(path: Path):
    torch = require("torch", purpose="reading a checkpoint")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # a tensor file that is not one: name it, never unpickle further
        raise CheckpointError(f"{path} is not a weights-only torch file ({type(exc).__name__}: {exc})") from None


def read(folder: str | Path, expected_digest: str | None = None, resume: bool = False) -> dict:
    """A verified checkpoint's contents: ``manifest``, ``policy`` (state dict), ``normalization`` (or None),
    and with ``resume`` also ``optimizer``, ``resume_arrays``, ``resume_json``, ``rng``."""
    folder = Path(folder)
    manifest = verify(folder, expected_digest)
    out = {"manifest": manifest, "policy": _torch_load(folder / POLICY), "normalization": None}
    if NORMALIZATION in manifest["files"]:
        try:
            with np.load(folder / NORMALIZATION, allow_pickle=False) as arrays:
                out["normalization"] = Normalization.from_arrays({k: arrays[k] for k in arrays.files})
        except (ValueError, KeyError, OSError) as exc:
            raise CheckpointError(f"{folder / NORMALIZATION} is not a normalization file ({exc})") from None
    if resume:
        missing = [n for n in (OPTIMIZER, RESUME_ARRAYS, RESUME_JSON, RNG) if n not in manifest["files"]]
        if missing:
            raise CheckpointError(f"{folder} cannot be resumed from: it holds no {missing}")
        out["optimizer"] = _torch_load(folder / OPTIMIZER)
        with np.load(folder / RESUME_ARRAYS, allow_pickle=False) as arrays:
            out["resume_arrays"] = {k: arrays[k] for k in arrays.files}
        try:
            out["resume_json"] = records.read_json(folder / RESUME_JSON)
        except ValueError as exc:
            raise CheckpointError(str(exc)) from None
        out["rng"] = _torch_load(folder / RNG)
    return out


# ------------------------------------------------------------------------------ runs of older versions
LEGACY_GLOBALS = {
    ("gymnasium.spaces.box", "Box"), ("numpy", "dtype"), ("numpy", "ndarray"),
    ("numpy._core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "scalar"),
    ("numpy.random._pcg64", "PCG64"), ("numpy.random._pickle", "__bit_generator_ctor"),
    ("numpy.random._pickle", "__generator_ctor"), ("numpy.random.bit_generator", "SeedSequence"),
    ("numpy.random.bit_generator", "__pyx_unpickle_SeedSequence"),
    ("stable_baselines3.common.running_mean_std", "RunningMeanStd"),
    ("stable_baselines3.common.vec_env.vec_normalize", "VecNormalize"),
}
"""the only globals an older run's ``*_vecnormalize.pkl`` may name; anything else (``os.system``, ...) is refused."""


def convert_sb3(zip_path: str | Path, stats_path: str | Path | None, folder: str | Path, meta: dict) -> str:
    """Write a checkpoint from an older run's SB3 zip and VecNormalize pickle, without running their code.

    The zip's ``policy.pth`` and ``policy.optimizer.pth`` are read with ``torch.load(weights_only=True)`` (its
    pickled ``data`` entry is never read); the statistics pickle is read by an unpickler that allows only
    ``LEGACY_GLOBALS`` and raises ``CheckpointError`` on any other. Returns the new checkpoint's digest.
    """
    import io
    import pickle
    import zipfile

    torch = require("torch", purpose="converting a checkpoint")
    zip_path = Path(zip_path)

    def weights(archive, name):
        size = archive.getinfo(name).file_size          # what it unpacks to, before it is unpacked
        if size > MAX_WEIGHTS:
            raise CheckpointError(f"{zip_path}: {name} unpacks to {size} bytes; allowed: at most {MAX_WEIGHTS} (a "
                                  "policy of this tutorial is under 1 MB): refused unread")
        return torch.load(io.BytesIO(archive.read(name)), map_location="cpu", weights_only=True)

    try:
        with zipfile.ZipFile(zip_path) as archive:
            policy = weights(archive, "policy.pth")
            optimizer = weights(archive, "policy.optimizer.pth") if "policy.optimizer.pth" in archive.namelist() \
                else None
    except CheckpointError:
        raise
    except Exception as exc:   # a bad zip, a missing entry, or what torch's weights-only unpickler refuses
        raise CheckpointError(f"{zip_path} is not an SB3 checkpoint zip with a weights-only policy.pth "
                              f"({type(exc).__name__}: {str(exc)[:200]})") from None
    if not isinstance(policy, dict) or not all(isinstance(v, torch.Tensor) for v in policy.values()):
        raise CheckpointError(f"{zip_path}: policy.pth holds a {type(policy).__name__}, not a state dict of tensors")

    class Restricted(pickle.Unpickler):
        def find_class(self, module, name):
            if (module, name) not in LEGACY_GLOBALS:
                raise CheckpointError(f"{stats_path} names {module}.{name}, which a normalisation file has no "
                                      "reason to: refused (it could run code)")
            return super().find_class(module, name)

    normalization = None
    if stats_path is not None and Path(stats_path).exists():
        try:
            vecnorm = Restricted(io.BytesIO(records.read_bounded(stats_path))).load()
        except (pickle.UnpicklingError, EOFError, AttributeError, ValueError, TypeError, IndexError) as exc:
            if isinstance(exc, CheckpointError):
                raise
            raise CheckpointError(f"{stats_path} is not a VecNormalize statistics file ({exc})") from None
        try:
            normalization = Normalization.of(vecnorm)
        except (AttributeError, TypeError, ValueError, KeyError) as exc:
            raise CheckpointError(f"{stats_path} holds a {type(vecnorm).__name__}, not VecNormalize statistics "
                                  f"({exc})") from None
    return write(folder, {**meta, "converted_from": {Path(zip_path).name: _sha256(zip_path)}}, policy, optimizer,
                 normalization)
