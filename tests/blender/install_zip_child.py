"""Child process of ``test_install_zip.py``: install the built extension zip into a fresh ``bpy`` and use it.

Run as ``python install_zip_child.py ZIP OUT_DIR`` (bpy from PyPI) or ``blender --background
--factory-startup --python install_zip_child.py -- ZIP OUT_DIR`` (a real Blender), with
``BLENDER_USER_RESOURCES`` (and the other ``BLENDER_USER_*`` variables) pointing at an empty directory, so the
user's own Blender configuration is never touched. With bpy from PyPI, before ``bpy`` is imported the
interpreter's site-packages is cut down to ``bpy`` and what ``bpy`` itself depends on (what a Blender install
ships: numpy, requests, ...). mujoco and the rest of the project's dependencies are therefore *not* importable
unless the extension's bundled wheels provide them, exactly as in a real Blender.

Prints one line ``WALKER_INSTALL_RESULT {json}`` and leaves with ``os._exit`` (status 0 = every step passed),
so a crash at interpreter exit in some bpy builds (seen with 4.2) cannot change the outcome.
"""

from __future__ import annotations

import importlib.metadata as md
import json
import os
import re
import site
import sys
import tempfile
import traceback
import zipfile
from pathlib import Path
from typing import Any

EXTENSION_ID = "walker"
REPO = "user_default"
MODULE = f"bl_ext.{REPO}.{EXTENSION_ID}"
MAX_TIME_S = 2.0  # Short walk: the flow, not the gait, is under test here.
EXPORTS = (("FBX", ".fbx"), ("GLB", ".glb"), ("BVH", ".bvh"))


def _requirement_name(requirement: str) -> str | None:
    """Distribution name of a Requires-Dist entry, None for extras-only requirements."""
    if "extra ==" in requirement.replace('"', "'").replace("extra==", "extra =="):
        return None
    match = re.match(r"[A-Za-z0-9][A-Za-z0-9._-]*", requirement)
    return match.group(0) if match else None


def _closure(root: str) -> list[md.Distribution]:
    seen: dict[str, md.Distribution] = {}
    todo = [root]
    while todo:
        name = todo.pop()
        key = re.sub(r"[-_.]+", "-", name).lower()
        if key in seen:
            continue
        try:
            dist = md.distribution(name)
        except md.PackageNotFoundError:
            continue  # An optional/platform-specific dependency that is not installed.
        seen[key] = dist
        todo += [n for r in dist.requires or [] if (n := _requirement_name(r))]
    return list(seen.values())


def isolate_site_packages() -> Path:
    """Replace site-packages on sys.path by a directory holding only bpy and its own dependencies."""
    site_dirs = [Path(p).resolve() for p in site.getsitepackages() if Path(p).is_dir()]
    shim = Path(tempfile.mkdtemp(prefix="blender-python-", dir=os.environ.get("WALKER_TEST_SCRATCH")))
    for dist in _closure("bpy"):
        base = Path(str(dist.locate_file(""))).resolve()
        tops = {Path(str(f)).parts[0] for f in dist.files or [] if not str(f).startswith("..")}
        for top in tops:
            src = base / top
            if src.exists() and not (shim / top).exists():
                (shim / top).symlink_to(src)
    resolved = [(p, Path(p).resolve() if p else None) for p in sys.path]
    sys.path[:] = [p for p, r in resolved if r is None or r not in site_dirs]
    sys.path.append(str(shim))
    return shim


def run(zip_path: Path, out_dir: Path, report: dict[str, Any]) -> None:
    report["steps"] = []

    def step(name: str, **info: Any) -> None:
        report["steps"].append(name)
        report.update(info)
        print(f"install_zip_child: {name} {info if info else ''}", flush=True)

    if "bpy" in sys.modules:
        step("inside a Blender binary")  # Blender's own Python: nothing to isolate.
    else:
        shim = isolate_site_packages()
        try:
            import mujoco  # noqa: F401

            raise AssertionError("mujoco importable before the extension is installed: isolation failed")
        except ImportError:
            pass
        step("isolated", shim=str(shim))

    import bpy

    step("bpy", version=bpy.app.version_string, background=bpy.app.background)
    prefs = bpy.context.preferences
    user_dir = Path(bpy.utils.user_resource("EXTENSIONS")).resolve()
    home = Path(os.environ["BLENDER_USER_RESOURCES"]).resolve()
    assert home in user_dir.parents, f"extensions dir {user_dir} is outside the isolated {home}"

    ret = bpy.ops.extensions.package_install_files(filepath=str(zip_path), repo=REPO, enable_on_install=True)
    assert ret == {"FINISHED"}, f"package_install_files returned {ret}"
    ext_dir = user_dir / REPO / EXTENSION_ID
    assert (ext_dir / "blender_manifest.toml").is_file(), f"not installed in {ext_dir}"
    assert MODULE in prefs.addons, f"{MODULE} not enabled after install"
    with zipfile.ZipFile(zip_path) as zf:
        packaged = [n for n in zf.namelist() if not n.endswith("/") and not n.startswith("wheels/")]
    missing = [n for n in packaged if not (ext_dir / n).is_file()]
    assert not missing, f"installed extension lacks {missing}"
    assert not (ext_dir / "tests").exists() and not (ext_dir / "walker_addon" / "tests").exists()
    step("installed", ext_dir=str(ext_dir), files=len(packaged))

    import mujoco

    wheel_site = user_dir / ".local"
    assert wheel_site in Path(mujoco.__file__).resolve().parents, (
        f"mujoco imported from {mujoco.__file__}, not from the extension's wheels under {wheel_site}"
    )
    import numpy

    step("bundled mujoco", mujoco=mujoco.__version__, mujoco_file=mujoco.__file__, numpy=numpy.__version__)

    # The whole flow, through the contract's operators and settings.
    scene = bpy.context.scene
    settings = scene.walker
    target = bpy.data.objects.new("WalkerTestTarget", None)
    scene.collection.objects.link(target)
    target.location = (3.0, 0.0, 0.0)
    settings.target = target
    obstacles = bpy.data.collections.new("WalkerTestObstacles")
    scene.collection.children.link(obstacles)
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(1.5, 2.5, 0.5))
    cube = bpy.context.active_object
    for coll in list(cube.users_collection):
        coll.objects.unlink(cube)
    obstacles.objects.link(cube)
    settings.obstacles = obstacles
    if hasattr(settings, "max_time_s"):
        settings.max_time_s = MAX_TIME_S
    actions_before = set(bpy.data.actions.keys())

    for name, call in (
        ("build_character", bpy.ops.walker.build_character),
        ("generate", bpy.ops.walker.generate),
        ("bake", bpy.ops.walker.bake),
    ):
        ret = call()
        assert ret == {"FINISHED"}, f"walker.{name} returned {ret}"
        step(name)
    new_actions = sorted(set(bpy.data.actions.keys()) - actions_before)
    assert new_actions, "bake created no Action"
    step("baked", actions=new_actions)

    exported: dict[str, int] = {}
    for fmt, ext in EXPORTS:
        path = out_dir / f"walk{ext}"
        ret = bpy.ops.walker.export(format=fmt, filepath=str(path))
        assert ret == {"FINISHED"}, f"walker.export(format={fmt!r}) returned {ret}"
        assert path.is_file() and path.stat().st_size > 0, f"walker.export(format={fmt!r}) wrote no {path}"
        exported[fmt] = path.stat().st_size
    step("exported", exported=exported)

    # Disable, then remove, as from the Preferences.
    ret = bpy.ops.preferences.addon_disable(module=MODULE)
    assert ret == {"FINISHED"}, f"addon_disable returned {ret}"
    assert MODULE not in prefs.addons, "still enabled after addon_disable"
    assert not hasattr(bpy.types.Scene, "walker"), "Scene.walker left behind after disable"
    left = [n for n in dir(bpy.ops.walker) if not n.startswith("_")]
    assert not left, f"walker operators left registered after disable: {left}"
    step("disabled")

    ret = bpy.ops.extensions.package_uninstall(repo_directory=str(user_dir / REPO), pkg_id=EXTENSION_ID)
    assert ret == {"FINISHED"}, f"package_uninstall returned {ret}"
    assert not ext_dir.exists(), f"{ext_dir} still exists after uninstall"
    leftover = sorted(str(p.relative_to(wheel_site)) for p in wheel_site.rglob("mujoco") if p.is_dir())
    assert not leftover, f"bundled wheels left behind after uninstall: {leftover}"
    step("removed")


def main() -> None:
    args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    zip_path, out_dir = Path(args[0]).resolve(), Path(args[1]).resolve()
    report: dict[str, Any] = {"ok": False}
    try:
        run(zip_path, out_dir, report)
        report["ok"] = True
    except BaseException as exc:  # The parent needs every failure as a result line.
        report.update(error=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc())
    # Own line: Blender's error reports may leave the current line unterminated.
    sys.stdout.flush()
    print("\nWALKER_INSTALL_RESULT " + json.dumps(report), flush=True)
    sys.stderr.flush()
    os._exit(0 if report["ok"] else 1)


if __name__ == "__main__":
    main()
