"""A camera driver behind rosbridge, for the tests: one ``sensor_msgs/Image`` topic.

A rosbridge v2 server on 127.0.0.1 (a free port) in a thread of the test process: it
accepts ``subscribe`` to its topic (recording the type asked for) and, while publishing,
sends every subscriber a frame every ``period_s`` (``frame(n)``: the message of frame
``n``). Faults: :meth:`pause` stops the stream (the connection stays up), :meth:`drop`
aborts every connection. :meth:`stop` ends the server.
"""

from __future__ import annotations

import asyncio
import base64
import json
import threading
from collections.abc import Callable
from typing import Any

import numpy as np


def image_msg(image: np.ndarray, encoding: str = "rgb8", pad: int = 0) -> dict[str, Any]:
    """A ``sensor_msgs/Image`` (as rosbridge sends it) of an RGB image, re-encoded."""
    rgb = np.asarray(image, dtype=np.uint8)
    if encoding == "bgr8":
        pixels = rgb[:, :, ::-1]
    elif encoding == "rgba8":
        pixels = np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), 255, np.uint8)], axis=2)
    elif encoding == "mono8":
        pixels = rgb[:, :, :1]
    else:
        pixels = rgb
    h, w, c = pixels.shape
    rows = np.zeros((h, w * c + pad), np.uint8)
    rows[:, :w * c] = pixels.reshape(h, w * c)
    return {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "camera"},
            "height": h, "width": w, "encoding": encoding, "is_bigendian": 0,
            "step": w * c + pad, "data": base64.b64encode(rows.tobytes()).decode()}


class ImageTopicServer:
    """See the module docstring."""

    def __init__(self, topic: str, frame: Callable[[int], dict[str, Any]],
                 period_s: float = 0.02) -> None:
        self.topic, self.frame, self.period_s = topic, frame, period_s
        self.types: list[str] = []
        self.sent = 0
        self.publishing = threading.Event()
        self.publishing.set()
        self._clients: set[Any] = set()
        self._ready = threading.Event()
        self._loop = asyncio.new_event_loop()
        self._stop: asyncio.Event | None = None
        self._thread = threading.Thread(target=self._run, name="image-topic", daemon=True)
        self._thread.start()
        if not self._ready.wait(10.0):
            raise RuntimeError("the image topic server did not start")

    @property
    def url(self) -> str:
        """``ws://127.0.0.1:PORT``."""
        return f"ws://127.0.0.1:{self.port}"

    def _run(self) -> None:
        asyncio.set_event_loop(self._loop)
        self._loop.run_until_complete(self._serve())

    async def _serve(self) -> None:
        from websockets.asyncio.server import serve

        self._stop = asyncio.Event()
        async with serve(self._handler, "127.0.0.1", 0, compression=None) as server:
            self.port = int(server.sockets[0].getsockname()[1])
            self._ready.set()
            pump = asyncio.create_task(self._pump())
            await self._stop.wait()
            pump.cancel()

    async def _handler(self, ws: Any) -> None:
        try:
            async for raw in ws:
                msg = json.loads(raw)
                if msg.get("op") == "subscribe" and msg.get("topic") == self.topic:
                    self.types.append(msg.get("type", ""))
                    self._clients.add(ws)
        except Exception:
            pass
        finally:
            self._clients.discard(ws)

    async def _pump(self) -> None:
        n = 0
        while True:
            await asyncio.sleep(self.period_s)
            if not self.publishing.is_set() or not self._clients:
                continue
            n += 1
            text = json.dumps({"op": "publish", "topic": self.topic, "msg": self.frame(n)})
            for ws in list(self._clients):
                try:
                    await ws.send(text)
                except Exception:
                    self._clients.discard(ws)
            self.sent = n

    def pause(self) -> None:
        """Stop publishing (the connections stay open)."""
        self.publishing.clear()

    def drop(self) -> None:
        """Abort every connection (a lost link)."""

        def abort() -> None:
            for ws in list(self._clients):
                ws.transport.abort()

        self._loop.call_soon_threadsafe(abort)

    def stop(self) -> None:
        """End the server and its thread."""
        if self._stop is not None:
            self._loop.call_soon_threadsafe(self._stop.set)
        self._thread.join(5.0)
