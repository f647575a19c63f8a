"""The built extension zip installs into Blender like *Install from Disk*, works, and uninstalls cleanly.

Needs the zip for this machine's platform in ``dist/`` (``uv run --group build python
scripts/build_extension.py``; ``.ci/run`` builds it first) and ``bpy``. The work happens in a child process
(``install_zip_child.py``) because Blender's user directories must be chosen before ``bpy`` is imported, the
extension must not collide with the add-on other tests register from the source tree, and mujoco must come
from the zip's bundled wheels rather than from this environment.
"""

from __future__ import annotations

import importlib.util
import json
import os
import platform
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CHILD = Path(__file__).with_name("install_zip_child.py")
RESULT_MARKER = "WALKER_INSTALL_RESULT "
TIMEOUT_S = 600
# Set by .ci/run: in CI a missing zip or bpy is a failure, not a skip.
REQUIRED = bool(os.environ.get("WALKER_CI_REQUIRE_ZIP"))


def _skip(reason: str) -> None:
    if REQUIRED:
        pytest.fail(f"{reason} (WALKER_CI_REQUIRE_ZIP is set)")
    pytest.skip(reason)


def _platform() -> str | None:
    machine = platform.machine().lower()
    arch = {"x86_64": "x64", "amd64": "x64", "arm64": "arm64", "aarch64": "arm64"}.get(machine)
    system = {"linux": "linux", "darwin": "macos", "win32": "windows"}.get(sys.platform)
    return f"{system}-{arch}" if system and arch else None


def _built_zip() -> Path:
    manifest = tomllib.loads((ROOT / "blender_manifest.toml").read_text(encoding="utf-8"))
    plat = _platform()
    if plat not in manifest["platforms"]:
        _skip(f"the extension is not built for this platform ({plat})")
    assert plat is not None
    zip_path = ROOT / "dist" / f"{manifest['id']}-{manifest['version']}-{plat.replace('-', '_')}.zip"
    if not zip_path.is_file():
        build = "uv run --group build python scripts/build_extension.py"
        _skip(f"{zip_path.relative_to(ROOT)} not built; run `{build}`")
    return zip_path


@pytest.mark.blender
@pytest.mark.slow
def test_install_zip_enable_flow_disable_remove(tmp_path: Path) -> None:
    if importlib.util.find_spec("bpy") is None:
        _skip("bpy is not installed in this environment")
    zip_path = _built_zip()

    user = tmp_path / "blender_user"
    out = tmp_path / "out"
    user.mkdir()
    out.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("BLENDER_", "PYTHON"))}
    env.update(
        BLENDER_USER_RESOURCES=str(user),
        BLENDER_USER_CONFIG=str(user / "config"),
        BLENDER_USER_SCRIPTS=str(user / "scripts"),
        BLENDER_USER_DATAFILES=str(user / "datafiles"),
        BLENDER_USER_EXTENSIONS=str(user / "extensions"),
        PYTHONNOUSERSITE="1",
        WALKER_TEST_SCRATCH=str(tmp_path),
    )
    cmd = [sys.executable, str(CHILD), str(zip_path), str(out)]
    if "bpy" in sys.modules and (blender := sys.modules["bpy"].app.binary_path):
        # Inside a real Blender (scripts/run_in_blender.sh): the child is a fresh Blender process.
        cmd = [
            blender,
            "--background",
            "--factory-startup",
            "--python-exit-code",
            "1",
            "--python",
            str(CHILD),
        ]
        cmd += ["--", str(zip_path), str(out)]
    # cwd outside the repository: the repository's walker_addon must not be importable by accident.
    proc = subprocess.run(
        cmd,
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    lines = [ln.split(RESULT_MARKER, 1)[1] for ln in proc.stdout.splitlines() if RESULT_MARKER in ln]
    out_tail, err_tail = proc.stdout[-6000:], proc.stderr[-6000:]
    context = f"exit {proc.returncode}\n--- stdout ---\n{out_tail}\n--- stderr ---\n{err_tail}"
    assert lines, f"the child printed no result\n{context}"
    report = json.loads(lines[-1])
    assert report["ok"], f"{report.get('error')}\n{report.get('traceback', '')}\n{context}"
    assert report["steps"][-1] == "removed", context
    assert set(report["exported"]) == {"FBX", "GLB", "BVH"}
    assert proc.returncode == 0, context


SYSCONFIG_PLATFORM = {
    "linux-x64": "linux-x86_64",
    "macos-arm64": "macosx-11.0-arm64",
    "windows-x64": "win-amd64",
}


@pytest.mark.blender
@pytest.mark.parametrize("plat", sorted(SYSCONFIG_PLATFORM))
def test_blender_installs_exactly_the_needed_wheels_on_each_platform(
    plat: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Blender's own wheel filter, pretending to run on ``plat``, picks one mujoco wheel for its Python."""
    if importlib.util.find_spec("bpy") is None:
        _skip("bpy is not installed in this environment")
    import sysconfig

    import bpy  # noqa: F401  (puts Blender's add-ons, among them bl_pkg, on sys.path)

    try:
        from bl_pkg import bl_extension_ops  # type: ignore[import-not-found]
    except ImportError:
        pytest.skip("this bpy has no bl_pkg")
    wheel_filter = getattr(bl_extension_ops, "_extensions_wheel_filter_for_this_system", None)
    if wheel_filter is None:
        pytest.skip("this bpy's bl_pkg has no _extensions_wheel_filter_for_this_system")

    manifest = tomllib.loads((ROOT / "blender_manifest.toml").read_text(encoding="utf-8"))
    monkeypatch.setattr(sysconfig, "get_platform", lambda: SYSCONFIG_PLATFORM[plat])
    chosen = sorted(w.rsplit("/", 1)[-1] for w in wheel_filter(manifest["wheels"]))
    cp = f"cp{sys.version_info[0]}{sys.version_info[1]}"
    mujoco = [w for w in chosen if w.startswith("mujoco-")]
    assert len(mujoco) == 1 and f"-{cp}-" in mujoco[0], chosen
    assert any(w.startswith("typing_extensions-") for w in chosen), chosen
    assert any(w.startswith("glfw-") for w in chosen) == (plat != "macos-arm64"), chosen
    assert not any(w.startswith("numpy-") for w in chosen), chosen
