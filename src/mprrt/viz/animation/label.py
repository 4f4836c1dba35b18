"""A line of text that changes every frame (an animation's clock or node count), drawn by Pillow.

Matplotlib's Agg backend lays text out and renders it glyph by glyph in Python: about 4 ms for
the path animation's 25-character clock, half the time a frame took, encoding included. Pillow
renders the same font file with FreeType in C in 0.4 ms. The label takes the place, font, size
and colour of an axes title that matplotlib has laid out, so it reads as that title would: the
two differ by a pixel here and there in anti-aliasing and kerning.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.text import Text

__all__ = ["FrameLabel"]


class FrameLabel:
    """Blends a short text into frames at the place of ``title``, a right-aligned axes title.

    ``title`` must have been drawn once (``canvas.draw()``), so that matplotlib has placed it;
    it is left empty, and the label is drawn into each frame instead of onto the canvas.
    """

    def __init__(self, title: Text) -> None:
        from matplotlib.colors import to_rgb
        from matplotlib.font_manager import findfont
        from PIL import ImageFont

        prop = title.get_fontproperties()
        pixels = prop.get_size_in_points() * title.figure.dpi / 72.0
        try:
            self._font = ImageFont.truetype(findfont(prop), size=pixels)
        except OSError:  # a font file FreeType can read but Pillow cannot open: Pillow's own
            self._font = ImageFont.load_default(size=pixels)
        x, y = title.get_transform().transform(title.get_position())
        height = title.figure.canvas.get_width_height()[1]
        self._right, self._baseline = float(x), float(height - y)  # image coordinates
        self._colour = np.array(to_rgb(title.get_color()), dtype=np.float32) * 255.0
        title.set_text("")

    def draw(self, frame: np.ndarray, text: str) -> np.ndarray:
        """Blend ``text`` into ``frame`` ((H, W, 3 or 4) uint8, changed in place); returns it."""
        from PIL import Image, ImageDraw

        if not text:
            return frame
        left, top, right, bottom = (int(v) for v in self._font.getbbox(text, anchor="rs"))
        if right <= left or bottom <= top:
            return frame
        mask = Image.new("L", (right - left, bottom - top), 0)
        ImageDraw.Draw(mask).text((-left, -top), text, font=self._font, fill=255, anchor="rs")
        # Where the mask lands, clipped to the frame.
        c0, r0 = round(self._right) + left, round(self._baseline) + top
        h, w = frame.shape[:2]
        cs, rs = max(c0, 0), max(r0, 0)
        ce, re = min(c0 + mask.width, w), min(r0 + mask.height, h)
        if ce <= cs or re <= rs:
            return frame
        alpha = np.asarray(mask, dtype=np.float32)[rs - r0 : re - r0, cs - c0 : ce - c0, None] / 255.0
        region = frame[rs:re, cs:ce, :3].astype(np.float32)
        region += (self._colour - region) * alpha
        frame[rs:re, cs:ce, :3] = np.rint(region).astype(np.uint8)
        return frame
