"""ROS map_server maps: a YAML file of metadata beside an image of the cells (nav2's format).

The YAML::

    image: depot.pgm          # path relative to the YAML's folder (or absolute)
    resolution: 0.05          # metres a pixel
    origin: [0.0, 0.0, 0.0]   # x, y, yaw of the lower-left pixel's lower-left corner
    negate: 0                 # 0/1 or false/true: 1 reads white as occupied
    occupied_thresh: 0.65
    free_thresh: 0.25
    mode: trinary             # optional: trinary (the default), scale or raw

The pixels are classified as current nav2 does (``nav2_map_server/src/map_io.cpp``,
``loadMapFromFile``, since navigation2 #5071, 2025):

* The image is made grey (GraphicsMagick's ``GrayscaleType``: Rec. 601 luma of the colour
  channels, not their mean, which nav2 used before), as 8-bit levels ``g``.
* *trinary* and *scale*: ``p = 1 - g / 255`` (``g / 255`` with ``negate``), in 32-bit floats as
  nav2 computes it. A pixel is occupied if ``p >= occupied_thresh``, free if
  ``p <= free_thresh`` (both inclusive), unknown in between; and unknown wherever the image has
  an alpha channel and the pixel is not fully opaque (alpha < 255), in both modes.
* *raw*: the grey level itself is the occupancy in percent, ``0..100``; any other level is
  unknown. Negate and alpha are ignored (as nav2 does).

nav2 publishes occupancy values (0 to 100, -1 unknown); a planning world needs occupied or free.
So in *scale* mode the cells strictly between the thresholds, which nav2 gives scaled values,
are unknown here as in *trinary* mode; in *raw* mode a level ``v`` is occupied if
``v / 100 >= occupied_thresh`` and free if ``v / 100 <= free_thresh`` (the file's own
thresholds: nav2 leaves the cut to its consumers). Unknown cells are obstacles unless the caller
asks for them to be free: a robot should not drive where nobody has looked.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path as FilePath

import numpy as np

from .._yamlfile import input_path, read_yaml, short_repr
from ..errors import InvalidInputError, MapFormatError
from .grid_image import grid_world, read_grey_image
from .world import World

__all__ = ["MODES", "ROS_KEYS", "UNKNOWN_CHOICES", "classify_pixels", "is_ros_map", "load_ros_map"]

#: Keys a ROS map YAML must have (nav2 requires each); ``mode`` is optional.
ROS_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
#: The threshold modes, as nav2 names them (case-insensitive in the file).
MODES = ("trinary", "scale", "raw")
#: What unknown cells become.
UNKNOWN_CHOICES = ("occupied", "free")

UNKNOWN, FREE, OCCUPIED = -1, 0, 1


def is_ros_map(doc: object) -> bool:
    """True for a parsed YAML document that is a ROS map (it has ``image`` and ``resolution``)."""
    return isinstance(doc, Mapping) and "image" in doc and "resolution" in doc


def classify_pixels(
    grey: np.ndarray,
    alpha: np.ndarray | None = None,
    *,
    mode: str = "trinary",
    negate: bool = False,
    occupied_thresh: float = 0.65,
    free_thresh: float = 0.25,
) -> np.ndarray:
    """Classify 8-bit grey levels as nav2's map_server does (see the module docstring).

    Parameters
    ----------
    grey : numpy.ndarray of uint8, shape (H, W)
    alpha : numpy.ndarray of uint8, shape (H, W), optional
        Opacity; pixels below 255 are unknown in trinary and scale modes.
    mode : {"trinary", "scale", "raw"}
    negate : bool
    occupied_thresh, free_thresh : float
        In [0, 1], ``free_thresh < occupied_thresh`` (checked by :func:`load_ros_map`).

    Returns
    -------
    numpy.ndarray of int8, shape (H, W)
        1 occupied, 0 free, -1 unknown.

    Examples
    --------
    >>> grey = np.array([[0, 89, 90, 191, 192, 255]], dtype=np.uint8)
    >>> classify_pixels(grey, occupied_thresh=0.65, free_thresh=0.25).tolist()
    [[1, 1, -1, -1, 0, 0]]
    """
    levels = np.arange(256)
    table = np.full(256, UNKNOWN, dtype=np.int8)
    if mode == "raw":
        percent = levels / 100.0
        table[(levels <= 100) & (percent >= occupied_thresh)] = OCCUPIED
        table[(levels <= 100) & (percent <= free_thresh)] = FREE
        return table[grey]
    if mode not in ("trinary", "scale"):
        raise InvalidInputError(f"unknown map mode {mode!r}: use one of {', '.join(MODES)}")
    # nav2's arithmetic exactly: float32 levels, thresholds rounded to float32 by Eigen's
    # comparison with a scalar, free applied after occupied.
    shade = levels.astype(np.float32) / np.float32(255.0)
    p = shade if negate else np.float32(1.0) - shade
    table[p >= np.float32(occupied_thresh)] = OCCUPIED
    table[p <= np.float32(free_thresh)] = FREE
    classes = table[grey]
    if alpha is not None:
        classes[alpha < 255] = UNKNOWN
    return classes


def _number(doc: Mapping, key: str, source: str) -> float:
    value = doc[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise MapFormatError(f"{source}: field '{key}' must be a number, got {short_repr(value)}")
    try:
        number = float(value)
    except OverflowError:
        raise MapFormatError(f"{source}: field '{key}' is too large, got {short_repr(value)}") from None
    if not math.isfinite(number):
        raise MapFormatError(f"{source}: field '{key}' must be finite, got {short_repr(value)}")
    return number


def _metadata(doc: object, source: str) -> dict:
    """The YAML's fields, checked: every error names the file and the field."""
    if not isinstance(doc, Mapping):
        raise MapFormatError(f"{source}: expected a mapping of ROS map fields {list(ROS_KEYS)}")
    missing = [k for k in ROS_KEYS if k not in doc]
    if missing:
        raise MapFormatError(
            f"{source}: ROS map YAML is missing field(s) {missing}; it needs {list(ROS_KEYS)} "
            "(and optionally 'mode')"
        )
    # Other keys are left alone, as nav2 does: tools add their own.
    image = doc["image"]
    if not isinstance(image, str) or not image.strip():
        raise MapFormatError(f"{source}: field 'image' must be a file name, got {short_repr(image)}")
    if "\x00" in image:  # the system refuses such names with a ValueError, not an OSError
        raise MapFormatError(f"{source}: field 'image' {short_repr(image)} contains a NUL character")
    resolution = _number(doc, "resolution", source)
    if resolution <= 0:
        raise MapFormatError(f"{source}: field 'resolution' must be greater than 0, got {resolution:g}")
    origin = doc["origin"]
    if (
        not isinstance(origin, list)
        or len(origin) != 3
        or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in origin)
    ):
        raise MapFormatError(f"{source}: field 'origin' must be [x, y, yaw], got {short_repr(origin)}")
    try:
        ox, oy, yaw = (float(v) for v in origin)
    except OverflowError:
        raise MapFormatError(f"{source}: field 'origin' is out of range, got {short_repr(origin)}") from None
    if not all(math.isfinite(v) for v in (ox, oy, yaw)):
        raise MapFormatError(f"{source}: field 'origin' must be finite numbers, got {short_repr(origin)}")
    if yaw != 0.0:
        raise MapFormatError(
            f"{source}: field 'origin': a rotated map (yaw {yaw:g}) is not supported; the yaw must be 0"
        )
    negate = doc["negate"]
    if isinstance(negate, bool):
        pass
    elif isinstance(negate, int) and negate in (0, 1):
        negate = bool(negate)
    else:
        raise MapFormatError(
            f"{source}: field 'negate' must be 0, 1, false or true, got {short_repr(negate)}"
        )
    occ = _number(doc, "occupied_thresh", source)
    free = _number(doc, "free_thresh", source)
    for key, value in (("occupied_thresh", occ), ("free_thresh", free)):
        if not 0.0 <= value <= 1.0:
            raise MapFormatError(f"{source}: field '{key}' must be in [0, 1], got {value:g}")
    # nav2's map saver refuses the same ("Threshold_free must be smaller than threshold_occupied").
    if not free < occ:
        raise MapFormatError(f"{source}: free_thresh ({free:g}) must be less than occupied_thresh ({occ:g})")
    mode = doc.get("mode", "trinary")
    if not isinstance(mode, str) or mode.lower() not in MODES:
        raise MapFormatError(
            f"{source}: field 'mode' must be one of {', '.join(MODES)}, got {short_repr(mode)}"
        )
    return {
        "image": image,
        "resolution": resolution,
        "origin": (ox, oy),
        "negate": negate,
        "occupied_thresh": occ,
        "free_thresh": free,
        "mode": mode.lower(),
    }


def check_unknown(unknown: object) -> str:
    """``unknown`` if it is ``"occupied"`` or ``"free"``; else an :class:`InvalidInputError`."""
    if unknown not in UNKNOWN_CHOICES:
        raise InvalidInputError(
            f"unknown cells must be 'occupied' or 'free' (--unknown), got {short_repr(unknown)}"
        )
    return unknown  # type: ignore[return-value]


def load_ros_map(path: str | FilePath, *, unknown: str = "occupied", doc: object = None) -> World:
    """Load a ROS map_server map: its YAML and the image it names.

    Parameters
    ----------
    path : path-like
        The YAML file.
    unknown : {"occupied", "free"}
        What unknown cells become (see the module docstring for which cells are unknown):
        obstacles by default, the safe choice.
    doc : object, optional
        The YAML already parsed (by :func:`mprrt.world.load_map`); read from ``path`` if None.

    Returns
    -------
    World
        Just the grid: bounds its extent, named after the YAML's stem; no default start or goal.

    Raises
    ------
    MapFormatError
        Naming the file and field: a missing field, a resolution that is not positive (or so
        large that the map leaves the coordinate range), a rotated origin, thresholds outside
        [0, 1] or not ``free_thresh < occupied_thresh``, an unknown mode, a missing, unreadable
        or oversized image.
    InvalidInputError
        For ``unknown`` not ``"occupied"`` or ``"free"``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "m.pgm").write_bytes(b"P5 3 2 255 " + bytes([0, 255, 205, 255, 255, 0]))
    >>> _ = (d / "m.yaml").write_text(
    ...     "image: m.pgm\\nresolution: 0.5\\norigin: [1, 2, 0]\\nnegate: 0\\n"
    ...     "occupied_thresh: 0.65\\nfree_thresh: 0.196\\n")
    >>> w = load_ros_map(d / "m.yaml")
    >>> w.bounds.tolist(), w.grid.occupied[::-1].astype(int).tolist()
    ([1.0, 2.5, 2.0, 3.0], [[1, 0, 1], [0, 0, 1]])
    """
    check_unknown(unknown)
    p = input_path(path, "ROS map", InvalidInputError)
    source = str(p)
    if doc is None:
        doc = read_yaml(p, "map file", MapFormatError)
    meta = _metadata(doc, source)
    image_path = FilePath(meta["image"])
    if not image_path.is_absolute():
        image_path = p.parent / image_path
    image = read_grey_image(image_path)
    classes = classify_pixels(
        image.grey,
        image.alpha,
        mode=meta["mode"],
        negate=meta["negate"],
        occupied_thresh=meta["occupied_thresh"],
        free_thresh=meta["free_thresh"],
    )
    occupied = classes == OCCUPIED if unknown == "free" else classes != FREE
    # Image row 0 is the top of the map; the grid's row 0 is its bottom.
    return grid_world(occupied[::-1], meta["resolution"], meta["origin"], name=p.stem, source=source)
