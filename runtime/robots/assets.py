"""Locating example-robot-data's robot descriptions and resolving their resource URIs.

example-robot-data is a cmeel package: its files live under
``<site-packages>/cmeel.prefix/share/example-robot-data/robots/``. The share directory is found
through the installed distribution's file list (``importlib.metadata``), falling back to the
``cmeel`` module's prefix, never through a hard-coded site-packages path.
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
from functools import lru_cache
from pathlib import Path

DISTRIBUTION = "example-robot-data"
_SHARE_SUFFIX = ("cmeel.prefix", "share")


class AssetError(RuntimeError):
    """A robot description or one of its resources cannot be found."""


def _from_metadata() -> Path | None:
    try:
        dist = importlib.metadata.distribution(DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError:
        return None
    for entry in dist.files or ():
        parts = Path(str(entry)).parts
        if "example-robot-data" in parts and "robots" in parts:
            full = Path(str(dist.locate_file(entry)))
            index = len(full.parts) - len(parts) + parts.index("example-robot-data")
            return Path(*full.parts[: index + 1]).parent
    return None


def _from_cmeel() -> Path | None:
    spec = importlib.util.find_spec("cmeel")
    if spec is None or spec.origin is None:
        return None
    candidate = Path(spec.origin).resolve().parent.parent.joinpath(*_SHARE_SUFFIX)
    return candidate if (candidate / "example-robot-data").is_dir() else None


@lru_cache(maxsize=1)
def share_dir() -> Path:
    """The ``share`` directory that holds ``example-robot-data/robots/...``.

    Raises :class:`AssetError` naming the package to install when it is missing.
    """
    for finder in (_from_metadata, _from_cmeel):
        found = finder()
        if found is not None and (found / "example-robot-data" / "robots").is_dir():
            return found
    raise AssetError(
        f"the Python package {DISTRIBUTION!r} is not installed (or has no robots/ directory); "
        f"install it with `pip install {DISTRIBUTION}`"
    )


def robots_dir() -> Path:
    """``.../share/example-robot-data/robots``."""
    return share_dir() / "example-robot-data" / "robots"


def robot_file(description: str, relative: str) -> Path:
    """A file inside one robot description, e.g. ``robot_file("cassie_description",
    "robots/cassie_v2.sdf")``; raises :class:`AssetError` listing what exists when absent."""
    base = robots_dir() / description
    if not base.is_dir():
        known = sorted(p.name for p in robots_dir().iterdir() if p.is_dir())
        raise AssetError(f"no robot description {description!r} in {robots_dir()}; have {known}")
    path = base / relative
    if not path.is_file():
        raise AssetError(f"{description}: no file {relative!r} under {base}")
    return path


def resolve_uri(uri: str, *, relative_to: Path | None = None) -> Path:
    """Resolve ``model://``, ``package://`` and ``file://`` URIs (and plain relative paths).

    ``model://example-robot-data/robots/x/meshes/a.stl`` and the ``package://`` form both name
    a path below :func:`share_dir`; a plain path is taken relative to ``relative_to``.
    """
    for scheme in ("model://", "package://"):
        if uri.startswith(scheme):
            path = share_dir() / uri[len(scheme) :]
            break
    else:
        raw = uri[len("file://") :] if uri.startswith("file://") else uri
        path = Path(raw)
        if not path.is_absolute() and relative_to is not None:
            path = relative_to / path
    if not path.is_file():
        raise AssetError(f"resource {uri!r} resolves to {path}, which does not exist")
    return path
