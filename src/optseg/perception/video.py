"""Video in and out: MJPG .avi (what the OpenCV wheel writes and reads everywhere) or a folder of PNGs.

Writes go to a hidden sibling first and are renamed into place, so an interrupted render never leaves a
half-written video under the requested name.
"""
from __future__ import annotations

import contextlib
import os
import shutil
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError

DEFAULT_FPS = 15.0


def write_video(path, frames, fps: float) -> int:
    """Write BGR frames to ``path`` (``.avi``: MJPG; a folder: ``000000.png`` …); returns the count."""
    path = Path(path)
    partial = path.with_name(f".{path.stem}.{os.getpid()}.partial{path.suffix}")
    count = 0
    try:
        if path.suffix.lower() == ".avi":
            writer = None
            for frame in frames:
                if writer is None:
                    writer = cv2.VideoWriter(str(partial), cv2.VideoWriter_fourcc(*"MJPG"), fps,
                                             (frame.shape[1], frame.shape[0]))
                    writer.set(cv2.VIDEOWRITER_PROP_QUALITY, 95)
                writer.write(frame)
                count += 1
            if writer is not None:
                writer.release()
        elif path.suffix:
            raise InputError(f"unknown video format {path.suffix!r}; use .avi or a folder for PNG frames", path)
        else:
            partial.mkdir(parents=True)
            for frame in frames:
                cv2.imwrite(str(partial / f"{count:06d}.png"), frame)
                count += 1
        if count == 0:
            raise InputError("nothing to write: no frames", path)
        if path.is_dir():
            shutil.rmtree(path)
        os.replace(partial, path)
    finally:
        if partial.is_dir():
            shutil.rmtree(partial)
        with contextlib.suppress(FileNotFoundError):
            partial.unlink()
    return count


def read_video(path):
    """``(frames, fps)``: an iterator of BGR frames and the frame rate (PNG folders: 15 fps).

    Raises :class:`InputError` when the video cannot be opened or holds no frame."""
    path = Path(path)
    if path.is_dir():
        files = sorted(path.glob("*.png"))
        if not files:
            raise InputError("no PNG frames in the folder", path)
        first = cv2.imread(str(files[0]))
        if first is None:
            raise InputError("cannot decode the first PNG frame", files[0])
        return _png_frames(first, files), DEFAULT_FPS
    if not path.is_file():
        raise InputError("no such video file", path)
    capture = cv2.VideoCapture(str(path))
    ok, first = capture.read() if capture.isOpened() else (False, None)
    if not ok:
        capture.release()
        raise InputError("cannot read a frame (not a video OpenCV can decode, or empty)", path)
    fps = capture.get(cv2.CAP_PROP_FPS) or DEFAULT_FPS
    return _capture_frames(first, capture), float(fps)


def open_camera(index: int):
    """Frames from webcam ``index`` until it stops (Ctrl-C ends a recording)."""
    capture = cv2.VideoCapture(index)
    ok, first = capture.read() if capture.isOpened() else (False, None)
    if not ok:
        raise InputError(f"cannot open camera {index}")
    return _capture_frames(first, capture), float(capture.get(cv2.CAP_PROP_FPS) or DEFAULT_FPS)


def _capture_frames(first: np.ndarray, capture):
    try:
        frame = first
        while frame is not None:
            yield frame
            ok, frame = capture.read()
            if not ok:
                frame = None
    finally:
        capture.release()


def _png_frames(first, files):
    yield first
    for name in files[1:]:
        frame = cv2.imread(str(name))
        if frame is None:
            raise InputError("cannot decode the PNG frame", name)
        yield frame
