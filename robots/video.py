"""A film's files: drawing.mp4 encoded frame by frame on a thread of its own, drawing.gif, final.png.

The MP4 is H.264 by FFmpeg's x264. A frame is handed to FFmpeg as YUV 4:2:0 (BT.601, studio swing: what its own
scaler makes of RGB for x264), converted here by OpenCV: Y of every pixel, U and V of each 2 x 2 block's mean
colour. FFmpeg's scaler took 1.4 ms of CPU a 968 x 360 frame for that, this 0.7 ms, and the pipe carries half
the bytes; the decoded films are as far from the frames as before (PSNR 38.7 dB against the rendered frames, as
FFmpeg's own conversion). A frame whose sides are not multiples of MACRO_BLOCK goes as RGB, FFmpeg scaling it up
to the next multiple (as imageio does).
"""

from __future__ import annotations

import queue
import threading
from pathlib import Path

import cv2
import imageio.v2 as imageio
import imageio_ffmpeg
import numpy as np

QUEUED_FRAMES = 16  # frames waiting for the encoder at most (a 968 x 360 frame is 1 MB)
GIF_FRAMES = 120  # the GIF keeps at most this many half-size frames (every k-th, k doubling as the film grows)
MACRO_BLOCK = 8
QUALITY = 5  # imageio's scale, 0-10: x264's constant-rate factor 25
# x264's "veryfast" preset, one thread (its own threads fought the film's and the drawing's for the two cores),
# sub-pixel motion refined once and no B-frames: the same PSNR against the frames as the preset alone (38.7 dB
# on the 12-line film), a third less of x264's CPU (1.6 -> 1.1 s there), the file 15% larger (212 against 185 KB)
X264 = ["-preset", "veryfast", "-threads", "1", "-x264-params", "subme=1:bframes=0"]


def i420(frame: np.ndarray) -> np.ndarray:
    """An RGB frame (h, w, 3) uint8, h and w even, as YUV 4:2:0 planes (3h/2, w) uint8: BT.601 studio swing, the
    chroma of each 2 x 2 block's mean colour."""
    h, w = frame.shape[:2]
    out = cv2.cvtColor(frame, cv2.COLOR_RGB2YUV_I420)  # every pixel's Y; U, V of each block's top-left pixel
    means = cv2.resize(frame, (w // 2, h // 2), interpolation=cv2.INTER_AREA)
    out[h:] = cv2.cvtColor(cv2.resize(means, (w, h), interpolation=cv2.INTER_NEAREST), cv2.COLOR_RGB2YUV_I420)[h:]
    return out


class VideoFiles:
    """drawing.mp4 written frame by frame (FFmpeg), drawing.gif from at most GIF_FRAMES half-size frames,
    final.png: memory stays flat however long the drawing is. The encoding runs on a thread of its own, behind
    a queue of at most QUEUED_FRAMES frames, so that rendering the next frames and encoding these overlap."""

    def __init__(self, folder: Path, fps: int):
        self.folder, self.fps = Path(folder), fps
        self._mp4 = None  # FFmpeg's pipe, opened at the first frame (its size)
        self._shape: tuple[int, ...] | None = None
        self._yuv = False  # frames go as YUV 4:2:0 (sides multiples of MACRO_BLOCK), else as RGB
        self._sent: np.ndarray | None = None  # the last frame given to FFmpeg, and its bytes
        self._bytes: np.ndarray | None = None
        self._gif: list[np.ndarray] = []
        self._every, self._seen = 2, 0
        self.last: np.ndarray | None = None
        self._queue: queue.Queue = queue.Queue(maxsize=QUEUED_FRAMES)
        self._failed: BaseException | None = None
        self._thread = threading.Thread(target=self._encode, name="cpgdraw-film-encoder", daemon=True)
        self._thread.start()

    def append(self, frame: np.ndarray) -> None:
        if self._failed is not None:
            raise self._failed
        self.last = frame
        self._queue.put(frame)  # blocks while QUEUED_FRAMES wait: memory stays flat

    def _encode(self) -> None:
        while (frame := self._queue.get()) is not None:
            if self._failed is not None:
                continue  # drain: the drawing hears of the failure at its next frame
            try:
                self._write(frame)
                if self._seen % self._every == 0:
                    h, w = frame.shape[:2]
                    self._gif.append(cv2.resize(frame, (w // 2, h // 2), interpolation=cv2.INTER_AREA))
                    if len(self._gif) > GIF_FRAMES:
                        self._gif, self._every = self._gif[::2], self._every * 2
                self._seen += 1
            except BaseException as e:  # FFmpeg gone, the disk full: told to the drawing, not lost on a thread
                self._failed = e

    def _write(self, frame: np.ndarray) -> None:
        frame = np.asarray(frame)
        if self._mp4 is None:
            if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
                raise ValueError(f"a film frame is (h, w, 3) uint8, got {frame.shape} {frame.dtype}")
            self._shape = frame.shape
            h, w = frame.shape[:2]
            self._yuv = h % MACRO_BLOCK == 0 and w % MACRO_BLOCK == 0
            self._mp4 = imageio_ffmpeg.write_frames(
                str(self.folder / "drawing.mp4"), (w, h), pix_fmt_in="yuv420p" if self._yuv else "rgb24", fps=self.fps,
                quality=QUALITY, codec="libx264", macro_block_size=MACRO_BLOCK, output_params=X264,
            )  # fmt: skip
            self._mp4.send(None)
        if frame.shape != self._shape:
            raise ValueError(f"every film frame is {self._shape}, got {frame.shape}")
        if frame is not self._sent:  # a still frame is the frame before, as is (a quarter of a film's): not converted
            self._sent, self._bytes = frame, i420(frame) if self._yuv else np.ascontiguousarray(frame)
        self._mp4.send(self._bytes)

    def _drain(self) -> None:
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()

    def _close_mp4(self) -> None:
        if self._mp4 is not None:
            self._mp4.close()
            self._mp4 = None

    def abort(self) -> None:
        self._drain()
        self._close_mp4()
        self._gif = []

    def finish(self) -> list[str]:
        """Close the files; their names."""
        self._drain()
        self._close_mp4()
        if self._failed is not None:
            raise self._failed
        if not self._gif:
            (self.folder / "drawing.mp4").unlink(missing_ok=True)
            return []
        _write_gif(self.folder / "drawing.gif", self._gif, 1000 * self._every / self.fps)
        imageio.imwrite(self.folder / "final.png", self.last, format="png")
        self._gif = []
        return ["drawing.gif", "drawing.mp4", "final.png"]


def _write_gif(path: Path, frames: list[np.ndarray], duration_ms: float) -> None:
    """The GIF of `frames`, every one in the palette of the last (which holds all the ink): 0.05 s for 120
    frames, where a palette made for each frame took 1.3-2 s."""
    from PIL import Image

    palette = Image.fromarray(frames[-1]).quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=duration_ms, loop=0, optimize=False)
