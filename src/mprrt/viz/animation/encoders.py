"""Frame sinks: GIF (Pillow) and MP4 (ffmpeg) behind one protocol, and the loop that feeds them.

``.gif`` is encoded with Pillow, every frame mapped onto one shared 256-colour palette (so
encoding costs about a millisecond a frame and only the changed part of a frame is stored);
``.mp4`` is encoded by piping raw RGB frames into ``ffmpeg``, which must be on the ``PATH``.
Files are written through :func:`mprrt._atomic.atomic_path`: a failure leaves nothing behind.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path as FilePath
from typing import Protocol

import numpy as np

from ..._atomic import atomic_path
from ...errors import MprrtError
from .canvas import KEY_COLOURS

__all__ = ["FrameSink", "GifSink", "Mp4Sink", "open_sink", "progress_bar", "write_frames"]


class FrameSink(Protocol):
    """Where frames go: :meth:`add` them, :meth:`extend_last`, then :meth:`finish` or :meth:`abort`.

    ``label`` describes the work done while frames are added, for the progress bar.
    """

    label: str

    def add(self, rgba: np.ndarray, repeat: int = 1) -> None:
        """Add a frame (an (H, W, 4) or (H, W, 3) uint8 array) shown for ``repeat`` frame times."""

    def extend_last(self, seconds: float) -> None:
        """Show the last frame ``seconds`` longer."""

    def finish(self) -> None:
        """Write out whatever is left; raise if encoding failed."""

    def abort(self) -> None:
        """Release the sink's resources; safe after :meth:`finish`, and called after it always."""


# --- progress ---------------------------------------------------------------------------------


class _NoProgress:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(total: int, desc: str, enabled: bool):
    """A tqdm bar on stderr of ``total`` frames, or a silent stand-in when not ``enabled``."""
    if not enabled:
        return _NoProgress()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="frame", file=sys.stderr, dynamic_ncols=True)


# --- GIF --------------------------------------------------------------------------------------


def _rgb255(color: str) -> tuple[int, int, int]:
    c = color.lstrip("#")
    return tuple(int(c[i : i + 2], 16) for i in (0, 2, 4))  # type: ignore[return-value]


def _pil_enum(module, group: str, name: str):
    """``Image.Quantize.MAXCOVERAGE`` and the like, or the plain constants of Pillow < 9.1."""
    holder = getattr(module, group, None)
    return getattr(holder, name) if holder is not None else getattr(module, name)


class GifSink:
    """Collect frames as palette images sharing one adaptive palette; save them as a GIF.

    The palette (255 colours) is computed once from ``palette_source``, an RGB image holding
    every colour the animation shows (its first and last frames, say); index 255 is kept free
    for transparency, so each frame stores only the pixels that changed, and every frame uses
    the one global colour table. Consecutive identical frames are merged into one longer frame.
    GIF delays are whole centiseconds: they are rounded so that their running total stays
    within 5 ms of the exact one, and never below 20 ms (browsers slow shorter delays down).
    The file is written by :meth:`finish`, with an "encoding GIF" bar when ``progress``.
    """

    _TRANSPARENT = 255
    label = "rendering"

    def __init__(
        self, target: FilePath, palette_source: np.ndarray, fps: float, progress: bool = False
    ) -> None:
        from PIL import Image

        self._image = Image
        self._target = target
        self._progress = progress
        # The drawing colours themselves, exactly, then an adaptive palette of the rest
        # (maximum coverage keeps rare colours, such as thin outlines, that median cut loses).
        colours: list[tuple[int, int, int]] = []
        for c in KEY_COLOURS:
            key = _rgb255(c)
            if key not in colours:
                colours.append(key)
        quantized = Image.fromarray(np.ascontiguousarray(palette_source)).quantize(
            colors=self._TRANSPARENT - len(colours),
            method=_pil_enum(Image, "Quantize", "MAXCOVERAGE"),
            dither=_pil_enum(Image, "Dither", "NONE"),
        )
        used = np.unique(np.asarray(quantized)).tolist()
        flat = quantized.getpalette() or [0, 0, 0]
        for i in used:
            c = tuple(flat[3 * i : 3 * i + 3])
            if len(c) == 3 and c not in colours:
                colours.append(c)  # type: ignore[arg-type]
        colours = colours[: self._TRANSPARENT]
        self._palette = Image.new("P", (1, 1))
        self._palette.putpalette([v for c in colours for v in c])
        # Padding colours no pixel uses, all different: Pillow maps each frame onto the palette
        # given to save() colour by colour, and a repeated colour costs it a quadratic search
        # (4 ms a frame, most of the encoding time of an 800-frame GIF).
        taken = set(colours)
        spares = ((255, g, 255 - b) for g in range(256) for b in range(256))
        padding = [c for c in spares if c not in taken][: 256 - len(colours)]
        self._global = bytes(v for c in colours + padding for v in c)
        self._no_dither = _pil_enum(Image, "Dither", "NONE")
        self._frame_ms = 1000.0 / fps
        self.frames: list = []
        self.durations: list[float] = []
        self._last: bytes | None = None

    def add(self, rgba: np.ndarray, repeat: int = 1) -> None:
        Image = self._image
        if repeat <= 0:
            return
        h, w = rgba.shape[:2]
        if rgba.shape[2] == 4:
            img = Image.frombuffer("RGBA", (w, h), np.ascontiguousarray(rgba), "raw", "RGBA", 0, 1)
            img = img.convert("RGB")
        else:
            img = Image.fromarray(np.ascontiguousarray(rgba))
        q = img.quantize(palette=self._palette, dither=self._no_dither)
        q.putpalette(self._global)  # the same indices: the global table, padding included
        data = q.tobytes()
        if data == self._last:
            self.durations[-1] += repeat * self._frame_ms
            return
        self._last = data
        self.frames.append(q)
        self.durations.append(repeat * self._frame_ms)

    def extend_last(self, seconds: float) -> None:
        if self.durations:
            self.durations[-1] += 1000.0 * seconds

    def delays_ms(self) -> list[int]:
        """Per-frame delays in whole centiseconds (as ms) whose running total tracks the exact one."""
        exact = np.cumsum(self.durations)
        ticks = np.round(exact / 10.0).astype(np.int64)
        delays = np.diff(np.concatenate([[0], ticks]))
        return [10 * max(2, int(d)) for d in delays]

    def finish(self) -> None:
        bar = progress_bar(len(self.frames), "encoding GIF", self._progress)
        first, rest = self.frames[0], self.frames[1:]
        bar.update(1)

        def counted() -> Iterator:
            for frame in rest:
                bar.update(1)
                yield frame

        try:
            first.save(
                self._target,
                format="GIF",
                save_all=True,
                append_images=counted(),
                duration=self.delays_ms(),
                loop=0,
                palette=self._global,
                optimize=True,
                transparency=self._TRANSPARENT,
                disposal=1,
            )
        finally:
            bar.close()

    def abort(self) -> None:
        self.frames.clear()


# --- MP4 --------------------------------------------------------------------------------------


class Mp4Sink:
    """Pipe raw RGB frames into ffmpeg, which writes an H.264 (or its default) MP4.

    Odd frame sizes are padded (white) to even ones, as H.264 needs.
    """

    label = "rendering + encoding MP4"

    def __init__(self, ffmpeg: str, target: FilePath, width: int, height: int, fps: float) -> None:
        self._fps = fps
        self._stderr = tempfile.TemporaryFile()
        cmd = [
            ffmpeg,
            "-hide_banner",
            "-loglevel",
            "error",
            "-nostdin",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-s",
            f"{width}x{height}",
            "-r",
            f"{fps:.6g}",
            "-i",
            "-",
            "-an",
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white",
            "-pix_fmt",
            "yuv420p",
            "-movflags",
            "+faststart",
            "-f",
            "mp4",
            str(target),
        ]
        self._proc = subprocess.Popen(
            cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=self._stderr
        )
        self._last: bytes | None = None

    def _stop(self) -> None:
        if self._proc.poll() is None:
            self._proc.kill()
            self._proc.wait()
        try:
            self._proc.stdin.close()  # type: ignore[union-attr]
        except (BrokenPipeError, OSError):
            pass

    def _fail(self) -> MprrtError:
        self._stop()
        self._stderr.seek(0)
        msg = self._stderr.read().decode("utf-8", "replace").strip().splitlines()
        detail = msg[-1] if msg else f"exit status {self._proc.returncode}"
        return MprrtError(f"ffmpeg failed to encode the MP4: {detail}")

    def _write(self, data: bytes, times: int) -> None:
        try:
            for _ in range(times):
                self._proc.stdin.write(data)  # type: ignore[union-attr]
        except (BrokenPipeError, OSError):
            raise self._fail() from None

    def add(self, rgba: np.ndarray, repeat: int = 1) -> None:
        self._last = np.ascontiguousarray(rgba[..., :3]).tobytes()
        self._write(self._last, repeat)

    def extend_last(self, seconds: float) -> None:
        # A video has no per-frame delays: the last frame is repeated.
        if self._last is not None:
            self._write(self._last, round(seconds * self._fps))

    def finish(self) -> None:
        try:
            self._proc.stdin.close()  # type: ignore[union-attr]
        except (BrokenPipeError, OSError):
            pass
        if self._proc.wait() != 0:
            raise self._fail()

    def abort(self) -> None:
        """Stop ffmpeg if it still runs (the partial file is removed by ``atomic_path``)."""
        self._stop()
        self._stderr.close()


# --- the shared loop --------------------------------------------------------------------------


def open_sink(
    target: FilePath,
    ffmpeg: str | None,
    *,
    fps: float,
    width: int,
    height: int,
    palette: Callable[[], np.ndarray],
    progress: bool,
) -> FrameSink:
    """A :class:`Mp4Sink` through ``ffmpeg``, or a :class:`GifSink` when ``ffmpeg`` is None.

    ``palette()`` is called only for a GIF: it renders an RGB image holding every colour shown.
    """
    if ffmpeg is None:
        return GifSink(target, palette(), fps, progress)
    return Mp4Sink(ffmpeg, target, width, height, fps)


def write_frames(
    target: FilePath,
    ffmpeg: str | None,
    frames: Iterable[tuple[np.ndarray, int]],
    total: int,
    *,
    fps: float,
    width: int,
    height: int,
    palette: Callable[[], np.ndarray],
    hold: float = 0.0,
    progress: bool = False,
) -> None:
    """Encode ``frames``, ``(rgba, repeat)`` pairs ``total`` frame times long, into ``target``.

    The last frame stays ``hold`` seconds longer. The file appears whole or not at all.
    """
    with atomic_path(target) as tmp:
        sink = open_sink(tmp, ffmpeg, fps=fps, width=width, height=height, palette=palette, progress=progress)
        try:
            bar = progress_bar(total, sink.label, progress)
            try:
                for rgba, repeat in frames:
                    sink.add(rgba, repeat)
                    bar.update(repeat)
                sink.extend_last(hold)
            finally:
                bar.close()
            sink.finish()
        finally:
            sink.abort()
