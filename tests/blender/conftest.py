"""Headless Blender tests against ``bpy`` from PyPI.

Before bpy is imported, Blender's user folders (config, scripts, extensions, datafiles) are pointed at a fresh
temporary folder so the tests neither read nor write the developer's own Blender setup, and outgoing network
connections are refused. Each test starts from ``read_factory_settings(use_empty=True)``.
"""

from __future__ import annotations

import os
import socket
import tempfile

import pytest

_USER = tempfile.mkdtemp(prefix="walker-bpy-user-")
for _var, _sub in (
    ("BLENDER_USER_RESOURCES", ""),
    ("BLENDER_USER_CONFIG", "config"),
    ("BLENDER_USER_SCRIPTS", "scripts"),
    ("BLENDER_USER_EXTENSIONS", "extensions"),
    ("BLENDER_USER_DATAFILES", "datafiles"),
):
    os.environ[_var] = os.path.join(_USER, _sub)
os.environ.setdefault("BLENDER_SYSTEM_SCRIPTS", "")
if not os.environ["BLENDER_SYSTEM_SCRIPTS"]:
    del os.environ["BLENDER_SYSTEM_SCRIPTS"]

_real_connect = socket.socket.connect


def _no_network(self, address):  # noqa: ANN001
    host = address[0] if isinstance(address, tuple) else address
    if isinstance(host, str) and host not in ("127.0.0.1", "::1", "localhost") and not host.startswith("/"):
        raise OSError(f"network access blocked in tests (tried {address!r})")
    return _real_connect(self, address)


socket.socket.connect = _no_network  # type: ignore[method-assign]

bpy = pytest.importorskip("bpy")

USER_DIR = _USER


@pytest.fixture
def factory_scene():
    """An empty factory-settings scene (and back to one afterwards)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    yield bpy.context.scene
    bpy.ops.wm.read_factory_settings(use_empty=True)


@pytest.fixture
def walker(factory_scene):
    """The add-on registered on a fresh empty scene; unregistered afterwards."""
    import walker_addon

    walker_addon.register()
    try:
        yield factory_scene.walker
    finally:
        walker_addon.unregister()


@pytest.fixture
def character(walker):
    """A built character at (1, 2) facing 30 degrees off -Y, a target 2 m ahead, a short walk."""
    import math

    arm_cursor = bpy.context.scene.cursor
    arm_cursor.location = (1.0, 2.0, 0.0)
    assert bpy.ops.walker.build_character() == {"FINISHED"}
    arm = walker.character
    arm.rotation_euler.z = math.radians(30.0)
    bpy.context.view_layer.update()
    walker.target.location = (
        1.0 + 2.0 * math.sin(math.radians(30.0)),
        2.0 - 2.0 * math.cos(math.radians(30.0)),
        0,
    )
    walker.max_time_s = 4.0
    walker.use_scene_fps = True
    bpy.context.scene.render.fps = 30
    return arm


def add_to_collection(obj, coll) -> None:
    for c in list(obj.users_collection):
        c.objects.unlink(obj)
    coll.objects.link(obj)


def new_collection(name: str):
    coll = bpy.data.collections.new(name)
    bpy.context.scene.collection.children.link(coll)
    return coll
