"""Camera frame sources for hardware worlds (the ABB gripper camera).

A source gives the newest RGB frame ``(stamp, image)`` without blocking, or ``None``
before the first one. Three are provided:

- :class:`RigCamera`: frames pushed over the rig channel (:mod:`bsc_gym.backends.rig`,
  ``{"op": "frame", ...}`` + raw RGB bytes): the emulator's rendered gripper camera, or a
  rig's frame grabber serving the same lines;
- :class:`OpenCVCamera`: an OpenCV capture device (``cv2.VideoCapture(index or URL)``,
  read on its own thread; needs ``opencv-python-headless``, the ``camera`` extra);
- :class:`RosImageCamera`: a ROS ``sensor_msgs/Image`` topic (a camera driver node's
  ``image_raw``) through a rosbridge server (roslibpy, the ``ros`` extra); raw 8-bit
  encodings (:data:`ROS_ENCODINGS`), decoded by :func:`image_from_ros`.
"""

from __future__ import annotations

import base64
import threading
import time
from typing import Any, Protocol

import numpy as np

from ..errors import BackendError, ConfigError, require_extra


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


#: ``sensor_msgs/Image`` encodings :func:`image_from_ros` decodes: channels and the
#: order that gives RGB (the ``image_encodings`` names of ROS).
ROS_ENCODINGS: dict[str, tuple[int, tuple[int, ...]]] = {
    "rgb8": (3, (0, 1, 2)), "bgr8": (3, (2, 1, 0)), "rgba8": (4, (0, 1, 2)),
    "bgra8": (4, (2, 1, 0)), "mono8": (1, (0, 0, 0)),
}


def image_from_ros(msg: dict[str, Any]) -> np.ndarray:
    """The RGB image ``(height, width, 3)`` uint8 of a ``sensor_msgs/Image`` as JSON.

    rosbridge sends ``data`` (``uint8[]``) as base64 text; a list of byte values is
    accepted too. Rows are ``step`` bytes apart (a driver may pad them); the padding
    is dropped, alpha is dropped, ``mono8`` is repeated on the three channels.

    Raises:
        BackendError: for an encoding not in :data:`ROS_ENCODINGS`, a non-positive or
            non-integer size, a ``step`` shorter than a row, or ``data`` of another
            length than ``step * height``; naming the values and what was expected.
    """
    encoding = msg.get("encoding")
    if encoding not in ROS_ENCODINGS:
        raise BackendError(f"sensor_msgs/Image encoding: expected one of "
                           f"{sorted(ROS_ENCODINGS)}, got {encoding!r}")
    channels, order = ROS_ENCODINGS[encoding]
    height, width, step = msg.get("height"), msg.get("width"), msg.get("step")
    for name, value in (("height", height), ("width", width), ("step", step)):
        if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
            raise BackendError(f"sensor_msgs/Image {name}: expected an integer > 0, got "
                               f"{value!r}")
    assert isinstance(height, int) and isinstance(width, int) and isinstance(step, int)
    if step < width * channels:
        raise BackendError(f"sensor_msgs/Image step: expected >= width * {channels} = "
                           f"{width * channels} bytes ({encoding}), got {step}")
    data = msg.get("data")
    try:
        if isinstance(data, str):
            raw = base64.b64decode(data, validate=True)
        elif isinstance(data, (list, tuple)):
            raw = bytes(data)  # values outside 0-255 raise ValueError
        else:
            raise TypeError("neither text nor a list")
    except (TypeError, ValueError) as exc:
        raise BackendError(f"sensor_msgs/Image data: expected base64 text or a list of "
                           f"byte values, got {type(data).__name__} ({exc})") from None
    if len(raw) != step * height:
        raise BackendError(f"sensor_msgs/Image data: expected step * height = "
                           f"{step * height} bytes, got {len(raw)}")
    rows = np.frombuffer(raw, dtype=np.uint8).reshape(height, step)
    pixels = rows[:, :width * channels].reshape(height, width, channels)
    return np.ascontiguousarray(pixels[:, :, list(order)])


class RosImageCamera:
    """A ``sensor_msgs/Image`` topic through rosbridge: the newest frame, decoded.

    Frames are decoded on roslibpy's thread as they arrive (:func:`image_from_ros`) and
    numbered from 1. A frame that cannot be decoded, or a lost connection, is kept as the
    source's error: :meth:`latest` raises it from then on (a world's step then fails and
    its robot is stopped), rather than serving an ever older frame.

    Args:
        url: ``ws://HOST:PORT`` of the rosbridge server.
        topic: the image topic (``/camera/image_raw``).
        ros_version: 1 or 2 (the message type's name, ``sensor_msgs/Image`` or
            ``sensor_msgs/msg/Image``).
        timeout_s: how long to wait for the connection, and then for the first frame.

    Raises:
        ConfigError: for a bad ``url``, ``topic`` or ``ros_version``.
        BackendError: no connection or no frame within ``timeout_s`` (naming the topic),
            or a first frame that cannot be decoded.
    """

    def __init__(self, url: str, topic: str, ros_version: int = 2,
                 timeout_s: float = 5.0) -> None:
        from .ros import RosbridgeLink, check_topic, check_url, ros_type

        check_url(url)
        check_topic("topic", topic)
        if ros_version not in (1, 2):
            raise ConfigError(f"ros_version: expected 1 or 2, got {ros_version!r}")
        self.url, self.topic = url, topic
        self._lock = threading.Lock()
        self._frame: tuple[float, np.ndarray, int] | None = None
        self._count = 0
        self._error: BackendError | None = None
        self._link = RosbridgeLink(url, timeout_s, self._lost)
        self._link.subscribe(topic, ros_type("sensor_msgs/Image", ros_version), self._on_image)
        deadline = time.monotonic() + timeout_s
        while True:
            with self._lock:
                if self._frame is not None or self._error is not None:
                    break
            if time.monotonic() >= deadline:
                self.close()
                raise BackendError(f"camera {topic} at {url}: no sensor_msgs/Image within "
                                   f"{timeout_s:g} s; is the camera driver publishing it?")
            time.sleep(0.005)
        if self._error is not None:
            self.close()
            raise self._error

    def _on_image(self, msg: dict[str, Any]) -> None:  # roslibpy's thread
        try:
            image = image_from_ros(msg)
        except BackendError as exc:
            with self._lock:
                self._error = self._error or BackendError(f"camera {self.topic}: {exc}")
            return
        with self._lock:
            self._count += 1
            self._frame = (time.monotonic(), image, self._count)

    def _lost(self, why: str) -> None:  # roslibpy's thread
        with self._lock:
            self._error = self._error or BackendError(f"camera {self.topic}: {why}")

    def latest(self) -> tuple[float, np.ndarray, int] | None:
        """The newest frame ``(wall arrival, RGB image, frame number)``.

        Raises:
            BackendError: once a frame could not be decoded or the link was lost.
        """
        with self._lock:
            if self._error is not None:
                raise self._error
            return self._frame

    def close(self) -> None:
        """Close the rosbridge connection (idempotent)."""
        self._link.close()
