"""Blender extension entry point: hands ``register``/``unregister`` over to :mod:`walker_addon`.

Blender imports this file as the extension's package (``bl_ext.<repo>.walker``), next to
``blender_manifest.toml``. It is deliberately inert at import time: nothing is imported until Blender calls
``register()``, so importing the repository root as a package (pytest's rootdir handling, tools that walk
the tree) is harmless, and ``python -m walker_addon`` never sees this file.
"""

from __future__ import annotations


def register() -> None:
    from .walker_addon import register as _register

    _register()


def unregister() -> None:
    from .walker_addon import unregister as _unregister

    _unregister()
