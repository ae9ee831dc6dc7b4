"""A minimal viser websocket client speaking the browser's protocol (tests, bench).

viser 1.1.1 wire format (``viser/infra/_infra.py``): server -> client frames are
``[u64 msgpack size][u64 compressed size][zstd(msgpack{"messages": [...]})][binary buffers]``;
client -> server frames are plain msgpack of ``Message.as_serializable_dict()``.  The
subprotocol ``viser-v<version>`` must match the server's version.

This client keeps every message it receives and can click GUI buttons, set GUI values
and send scene clicks, exactly as the browser does.
"""
from __future__ import annotations

import threading
import time

import msgspec
import viser
import zstandard
from viser import _messages
from websockets.sync.client import connect


class ViserClient:
    def __init__(self, url: str):
        ws_url = url.replace("http://", "ws://")
        self.ws = connect(ws_url, subprotocols=[f"viser-v{viser.__version__}"], max_size=None,
                          open_timeout=10)
        self.messages: list[tuple[float, dict]] = []
        self._cond = threading.Condition()
        self._zstd = zstandard.ZstdDecompressor()
        self._closed = False
        self._thread = threading.Thread(target=self._reader, daemon=True)
        self._thread.start()
        # viser counts a client as connected once it reports its camera (as the browser does
        # on load); the camera looks straight down at the section plane from z = 20.
        self.send(_messages.ViewerCameraMessage(
            wxyz=(0.0, 1.0, 0.0, 0.0), position=(5.0, 5.0, 20.0), fov=0.9, near=0.01, far=1000.0,
            image_height=720, image_width=1280, look_at=(5.0, 5.0, 0.0), up_direction=(0.0, 0.0, 1.0)))

    def _reader(self):
        try:
            for frame in self.ws:
                if not isinstance(frame, bytes):
                    continue
                n_inner = int.from_bytes(frame[0:8], "little")
                n_comp = int.from_bytes(frame[8:16], "little")
                inner = self._zstd.decompress(frame[16:16 + n_comp], max_output_size=n_inner)
                payload = msgspec.msgpack.decode(inner)
                now = time.perf_counter()
                with self._cond:
                    for m in payload["messages"]:
                        self.messages.append((now, m))
                    self._cond.notify_all()
        except Exception:  # noqa: BLE001 - connection closed
            pass
        finally:
            self._closed = True

    # -- receiving --------------------------------------------------------------------------
    def find(self, pred, since: int = 0) -> list[dict]:
        with self._cond:
            return [m for _, m in self.messages[since:] if pred(m)]

    def wait_for(self, pred, timeout: float = 10.0, since: int = 0) -> tuple[float, dict]:
        """(receive time, message) of the first message from index ``since`` on matching pred."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for t, m in self.messages[since:]:
                    if pred(m):
                        return t, m
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError("no matching message")
                self._cond.wait(left)

    @staticmethod
    def _apply(state: dict, m: dict) -> dict:
        if m["type"] == "GuiUpdateMessage":
            return {**state, **m["updates"]}
        if m["type"] == "GuiRemoveMessage":
            return {}
        return dict(m["props"]) if isinstance(m.get("props"), dict) else state

    def props(self, uuid: str, until: int | None = None) -> dict:
        """The GUI element's properties as the browser holds them after the first ``until``
        messages (all so far by default): its creation's props with every later update applied.
        viser sends a property only when it changed, and of several changes between two of its
        sends only the newest, so a wait for one particular update can miss what the page shows."""
        state: dict = {}
        with self._cond:
            for _, m in self.messages[:until]:
                if m.get("uuid") == uuid:
                    state = self._apply(state, m)
        return state

    def wait_props(self, uuid: str, pred, timeout: float = 10.0, since: int = 0) -> tuple[float, dict]:
        """(receive time, props) of the first message from index ``since`` on after which the
        element's props (as in ``props``) satisfy ``pred``."""
        deadline = time.monotonic() + timeout
        with self._cond:
            state, k = self.props(uuid, since), since
            while True:
                for t, m in self.messages[k:]:
                    k += 1
                    if m.get("uuid") == uuid:
                        state = self._apply(state, m)
                        if pred(state):
                            return t, state
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"the element never reached the state waited for (now {str(state)[:200]})")
                self._cond.wait(left)

    def count(self) -> int:
        with self._cond:
            return len(self.messages)

    def gui_uuid(self, label: str, type_name: str | None = None, timeout: float = 10.0) -> str:
        """uuid of the GUI element with this label (as the browser would see it)."""
        def pred(m):
            return (m.get("type", "").startswith("Gui") and isinstance(m.get("props"), dict)
                    and m["props"].get("label") == label and (type_name is None or m["type"] == type_name))
        _, m = self.wait_for(pred, timeout)
        return m["uuid"]

    # -- sending ----------------------------------------------------------------------------
    def send(self, message) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def click_button(self, label: str) -> None:
        self.send(_messages.GuiUpdateMessage(self.gui_uuid(label, "GuiButtonMessage"), {"value": True}))

    def set_value(self, label: str, value) -> None:
        self.send(_messages.GuiUpdateMessage(self.gui_uuid(label), {"value": value}))

    def click_scene(self, origin, direction) -> None:
        self.send(_messages.ScenePointerMessage(event_type="click", ray_origin=tuple(map(float, origin)),
                                                ray_direction=tuple(map(float, direction)),
                                                screen_pos=((0.5, 0.5),), modifier=None))

    def close(self) -> None:
        try:
            self.ws.close()
        except Exception:  # noqa: BLE001
            pass
        self._thread.join(2)
