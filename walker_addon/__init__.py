"""Walker: physically simulated walking animation (MuJoCo physics, analytic-IK gait, path planning).

Importing this package is cheap and needs neither bpy nor mujoco; Blender's ``register``/``unregister``
are forwarded to :mod:`walker_addon.blender.registration` only when Blender calls them.
"""

__version__ = "0.1.0"


def register() -> None:
    from .blender import registration

    registration.register()


def unregister() -> None:
    from .blender import registration

    registration.unregister()
