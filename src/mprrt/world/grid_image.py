"""Grid maps from images: decoding any image Pillow reads to grey levels, the project's own grid
PNG, and the world a grid of cells makes.

Image files are input like any other, so hostile ones must fail as a :class:`MapFormatError`
naming the file, quickly and in little memory: the file is read with a size limit, the image's
size is checked against :data:`~mprrt.world.occupancy.MAX_GRID_CELLS` from its header before any
pixel is decoded (Pillow opens lazily), and whatever Pillow raises on a truncated or garbled
file becomes one line naming the file. Pillow is imported when an image is read or written,
not with :mod:`mprrt`.
"""

from __future__ import annotations

import io
import re
import warnings
from dataclasses import dataclass
from pathlib import Path as FilePath

import numpy as np

from .._yamlfile import read_bytes as _read_bytes
from ..errors import MapFormatError
from .occupancy import MAX_GRID_CELLS, OccupancyGrid
from .world import BOUNDS_LIMIT, World

__all__ = ["GreyImage", "grid_world", "read_bytes", "read_grey_image", "read_grid_png", "write_grid_png"]

# Rows converted at a time from colour to grey: bounds the temporaries to a few tens of MB.
_BLOCK_CELLS = 1 << 22


@dataclass(frozen=True, eq=False)
class GreyImage:
    """An image as map loaders read it, row 0 at the top (as in the file).

    Attributes
    ----------
    grey : numpy.ndarray of uint8, shape (H, W)
        Lightness, 0 black to 255 white.
    alpha : numpy.ndarray of uint8, shape (H, W), or None
        Opacity, 255 opaque, for an image with an alpha channel (or a transparent colour); None
        for one without.
    mode : str
        Pillow's mode of the file's pixels (``"L"``, ``"RGBA"``, ``"P"``, ...), for messages.
    """

    grey: np.ndarray
    alpha: np.ndarray | None
    mode: str


def read_bytes(path: FilePath, kind: str) -> bytes:
    """The bytes of ``path``, at most ``MAX_FILE_BYTES``; a :class:`MapFormatError` names the file."""
    return _read_bytes(path, kind, MapFormatError)


def _luma(rgb: np.ndarray) -> np.ndarray:
    """Grey levels of 8-bit RGB pixels (..., 3): Rec. 601 luma in GraphicsMagick's integer form,
    ``(306 R + 601 G + 117 B) >> 10`` (the weights sum to 1024, so a grey pixel keeps its level).

    That is how nav2's map_server turns a colour image grey (``Magick::GrayscaleType``); with
    GraphicsMagick's 16-bit quantum the 8-bit result is the same, since scaling each sample by
    257 and the result back down by 257 (truncating) cancels exactly.
    """
    out = np.empty(rgb.shape[:-1], dtype=np.uint8)
    flat_in, flat_out = rgb.reshape(-1, 3), out.reshape(-1)
    for lo in range(0, len(flat_in), _BLOCK_CELLS):
        block = flat_in[lo : lo + _BLOCK_CELLS].astype(np.uint32)
        flat_out[lo : lo + _BLOCK_CELLS] = (306 * block[:, 0] + 601 * block[:, 1] + 117 * block[:, 2]) >> 10
    return out


def _decode(image, path: FilePath) -> GreyImage:
    """Grey levels and alpha of an opened Pillow image, by its mode."""
    mode = image.mode
    if mode in ("I;16", "I;16L", "I;16B", "I;16N", "I"):
        # 16-bit grey (a PGM with maxval above 255 opens as "I"): cut to 8 bits as GraphicsMagick
        # does for nav2, by truncating division by 257 (65535 -> 255, 257 k -> k).
        values = np.asarray(image)
        if mode == "I" and values.size and (values.min() < 0 or values.max() > 65535):
            raise MapFormatError(f"{path}: 32-bit grey image with values outside 0..65535: not a map image")
        grey = (values.astype(np.uint32) // 257).astype(np.uint8)
        return GreyImage(grey, None, mode)
    if mode == "F":
        raise MapFormatError(f"{path}: floating-point image (mode F): a map image has integer grey levels")
    transparent = "transparency" in image.info  # a transparent colour (PNG tRNS), or a GIF's
    if mode == "1":
        image = image.convert("L")
    elif mode in ("P", "PA"):
        image = image.convert("RGBA" if mode == "PA" or transparent else "RGB")
    elif mode == "L" and transparent:
        image = image.convert("LA")
    elif mode == "RGB" and transparent:
        image = image.convert("RGBA")
    elif mode not in ("L", "LA", "RGB", "RGBA"):
        # CMYK, YCbCr, premultiplied La/RGBa and the rest: through Pillow's conversion to RGB(A).
        image = image.convert("RGBA" if "A" in mode or "a" in mode else "RGB")
    pixels = np.asarray(image)
    if image.mode == "L":
        return GreyImage(pixels, None, mode)
    if image.mode == "LA":
        return GreyImage(np.ascontiguousarray(pixels[..., 0]), np.ascontiguousarray(pixels[..., 1]), mode)
    alpha = np.ascontiguousarray(pixels[..., 3]) if image.mode == "RGBA" else None
    return GreyImage(_luma(pixels[..., :3]), alpha, mode)


def read_grey_image(path: str | FilePath, kind: str = "map image") -> GreyImage:
    """Read an image file (PGM P2/P5 at 8 or 16 bits, PNG grey, RGB, RGBA, LA or palette, or any
    other format Pillow reads) as grey levels and alpha, row 0 at the top.

    Parameters
    ----------
    path : path-like
    kind : str
        What the file is, for messages (``"map image"``).

    Returns
    -------
    GreyImage

    Raises
    ------
    MapFormatError
        Naming the file: missing or unreadable, larger than ``MAX_FILE_BYTES``, not an image,
        truncated or corrupt, or of more than ``MAX_GRID_CELLS`` pixels (refused from its header,
        before decoding).
    """
    p = FilePath(path)
    data = read_bytes(p, kind)
    if not data:
        raise MapFormatError(f"{p}: {kind} is an empty file")
    from PIL import Image, UnidentifiedImageError

    try:
        with warnings.catch_warnings():
            # Pillow warns from 89 M pixels; the cell limit below is lower and says more.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            image = Image.open(io.BytesIO(data))
    except Image.DecompressionBombError as exc:
        # Pillow refuses a header of more than twice its own limit before we see the size.
        claimed = re.search(r"\((\d+) pixels\)", str(exc))
        size = f"{int(claimed.group(1)):,} pixels" if claimed else "too many pixels"
        raise MapFormatError(
            f"{p}: {kind} is too large: its header claims {size}, and a grid holds at most "
            f"{MAX_GRID_CELLS:,} cells"
        ) from None
    except UnidentifiedImageError:
        raise MapFormatError(
            f"{p}: {kind} is not an image in a format Pillow reads (PGM, PNG, ...)"
        ) from None
    except Exception as exc:  # Pillow raises many types on garbled headers
        raise MapFormatError(f"{p}: not a readable image ({_reason(exc)})") from None
    with image:
        width, height = image.size
        if width * height > MAX_GRID_CELLS:  # from the header, before a pixel is decoded
            raise MapFormatError(
                f"{p}: {kind} of {width} x {height} pixels is too large: a grid holds at most "
                f"{MAX_GRID_CELLS:,} cells"
            )
        try:
            image.load()
            return _decode(image, p)
        except MapFormatError:
            raise
        except Exception as exc:  # truncated data, a bad checksum, a decoder's own errors
            raise MapFormatError(f"{p}: cannot decode the image ({_reason(exc)})") from None


def _reason(exc: Exception) -> str:
    text = " ".join(str(exc).split())
    return text or type(exc).__name__


def read_grid_png(path: str | FilePath) -> np.ndarray:
    """The occupied cells of a grid image in the project's format: dark pixels (grey below 128)
    are occupied, light ones free; image row 0 is the top of the map.

    Returns
    -------
    numpy.ndarray of bool, shape (ny, nx)
        Row 0 the bottom of the map, as :class:`~mprrt.world.occupancy.OccupancyGrid` takes it.
    """
    image = read_grey_image(path, "grid image")
    return np.ascontiguousarray((image.grey < 128)[::-1])


def write_grid_png(occupied: np.ndarray, path: str | FilePath) -> None:
    """Write occupied cells (row 0 the bottom of the map) as an 8-bit grey PNG: black occupied,
    white free, image row 0 the top of the map. Writes ``path`` directly: callers stage it."""
    from PIL import Image

    pixels = np.where(np.asarray(occupied, dtype=bool)[::-1], 0, 255).astype(np.uint8)
    Image.fromarray(pixels).save(path, format="PNG")  # uint8 (H, W): mode L


def grid_world(
    occupied: np.ndarray,
    resolution: float,
    origin: tuple[float, float],
    *,
    name: str,
    source: str,
    field: str = "resolution",
) -> World:
    """A world of just a grid: bounds the grid's extent. Errors name ``source`` and, for a grid
    reaching too far from 0 (a resolution of 1e308, say), ``field`` or the origin.

    Parameters
    ----------
    occupied : numpy.ndarray of bool, shape (ny, nx)
        Row 0 the bottom of the map.
    resolution : float
    origin : (float, float)
    name, source, field : str
        The world's name; the file, and the field of the resolution (a name) or where else it
        came from (``"resolution (--resolution)"``), for messages.
    """
    ny, nx = occupied.shape
    ox, oy = float(origin[0]), float(origin[1])
    if not max(abs(ox), abs(oy)) <= BOUNDS_LIMIT:
        raise MapFormatError(
            f"{source}: field 'origin': [{ox:g}, {oy:g}] is out of range: a map must lie within "
            f"{BOUNDS_LIMIT:g} map units of 0"
        )
    res = float(resolution)
    with np.errstate(over="ignore"):
        reach = max(abs(ox + nx * res), abs(oy + ny * res))
    if not reach <= BOUNDS_LIMIT:  # also refuses inf (and NaN)
        where = f"field '{field}'" if field.isidentifier() else field  # a file's field, or an option
        raise MapFormatError(
            f"{source}: {where}: {res:g} a cell makes the {nx} x {ny} grid reach {reach:g} "
            f"from 0: a map must lie within {BOUNDS_LIMIT:g} map units of 0"
        )
    try:
        return World(None, grid=OccupancyGrid(occupied, res, [ox, oy]), name=name)
    except MapFormatError as exc:
        raise MapFormatError(f"{source}: {exc}") from None
