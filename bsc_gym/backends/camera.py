"""Camera frame sources for hardware worlds (the ABB gripper camera).

A source gives the newest RGB frame ``(stamp, image)`` without blocking, or ``None``
before the first one. Two are provided:

- :class:`RigCamera`: frames pushed over the rig channel (:mod:`bsc_gym.backends.rig`,
  ``{"op": "frame", ...}`` + raw RGB bytes): the emulator's rendered gripper camera, or a
  rig's frame grabber serving the same lines;
- :class:`OpenCVCamera`: an OpenCV capture device (``cv2.VideoCapture(index or URL)``,
  read on its own thread; needs ``opencv-python-headless``, the ``camera`` extra).

An image topic (ROS ``sensor_msgs/Image``) is not provided here.
"""

from __future__ import annotations

import threading
import time
from typing import Any, Protocol

import numpy as np

from ..errors import BackendError, require_extra


class CameraSource(Protocol):
    """What a world reads frames from."""

    def latest(self) -> tuple[float, np.ndarray, int] | None:
        """``(wall arrival, RGB image (H, W, 3) uint8, frame number)`` or ``None``."""
        ...

    def close(self) -> None:
        """Release the device."""
        ...


class RigCamera:
    """Frames from the rig channel."""

    def __init__(self, rig: Any) -> None:
        self.rig = rig

    def latest(self) -> tuple[float, np.ndarray, int] | None:
        """The newest frame the rig channel delivered."""
        frame = self.rig.frame
        if frame is None:
            return None
        _t, image, wall = frame
        return wall, image, int(self.rig.frames)

    def close(self) -> None:
        """Nothing to release (the rig channel is the world's)."""


class OpenCVCamera:
    """An OpenCV capture device read on a thread (BGR converted to RGB).

    Args:
        device: a device index (``0``) or a stream URL.
        timeout_s: how long to wait for the first frame.
    """

    def __init__(self, device: int | str, timeout_s: float = 5.0) -> None:
        require_extra("cv2", "camera", "An OpenCV camera source")
        import cv2

        self._cv2 = cv2
        self.cap = cv2.VideoCapture(device)
        if not self.cap.isOpened():
            raise BackendError(f"camera {device!r}: OpenCV cannot open it")
        self._frame: tuple[float, np.ndarray, int] | None = None
        self._count = 0
        self._closed = False
        self._thread = threading.Thread(target=self._run, name="camera", daemon=True)
        self._thread.start()
        deadline = time.monotonic() + timeout_s
        while self._frame is None and time.monotonic() < deadline:
            time.sleep(0.01)
        if self._frame is None:
            self.close()
            raise BackendError(f"camera {device!r}: no frame within {timeout_s:g} s")

    def _run(self) -> None:
        while not self._closed:
            ok, bgr = self.cap.read()
            if not ok:
                time.sleep(0.005)
                continue
            self._count += 1
            self._frame = (time.monotonic(), self._cv2.cvtColor(bgr, self._cv2.COLOR_BGR2RGB),
                           self._count)

    def latest(self) -> tuple[float, np.ndarray, int] | None:
        """The newest frame."""
        return self._frame

    def close(self) -> None:
        """Stop the thread, release the device."""
        self._closed = True
        self._thread.join(1.0)
        self.cap.release()
