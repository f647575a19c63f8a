"""Build the Blender extension: one zip per platform, validated by Blender's own extension tool.

Usage (from the repository root)::

    uv run --group build python scripts/build_extension.py            # download wheels, build, validate
    uv run --group build python scripts/build_extension.py --offline  # reuse wheels/ (no download)

Steps:

1. Read the pinned versions of the bundled packages (mujoco and the few of its dependencies ``import mujoco``
   needs) from ``uv.lock``, so the extension ships exactly what the tests ran against.
2. ``pip download --only-binary=:all: --no-deps --platform ... --python-version ...`` them into ``wheels/``
   (gitignored) for linux-x64, macos-arm64 and windows-x64 x Python 3.11 (Blender 4.2-5.0) and 3.13
   (Blender 5.1+); check every file's sha256 against ``uv.lock``; delete stale wheels. numpy is never bundled.
3. Rewrite ``version`` (from pyproject.toml), ``platforms`` and ``wheels`` in ``blender_manifest.toml``.
4. Build with ``blender_ext.py build --split-platforms`` (the script behind ``blender --command extension
   build``; it ships inside the ``bpy`` wheel and runs under plain Python), then ``blender_ext.py validate``
   each zip, then check each zip's contents. Zips go to ``dist/``.

Exit status 0 when every zip was built and validated, 1 otherwise.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MANIFEST = ROOT / "blender_manifest.toml"
WHEELS_DIR = ROOT / "wheels"
DEFAULT_DIST = ROOT / "dist"

# Python versions of the Blender releases the extension supports: 4.2-5.0 use 3.11, 5.1+ use 3.13.
PYTHON_VERSIONS: tuple[str, ...] = ("3.11", "3.13")


@dataclass(frozen=True)
class Platform:
    """A Blender extension platform and the wheel platform tag pip should download for it."""

    name: str  # Blender's platform name, as in the manifest's `platforms`.
    pip_platform: str  # pip --platform (pip also accepts older manylinux/macosx tags compatible with it).


PLATFORMS: tuple[Platform, ...] = (
    Platform("linux-x64", "manylinux_2_28_x86_64"),
    Platform("macos-arm64", "macosx_11_0_arm64"),
    Platform("windows-x64", "win_amd64"),
)


@dataclass(frozen=True)
class Bundled:
    """A package the extension bundles, and on which platforms ``import mujoco`` needs it."""

    name: str  # As spelled in uv.lock.
    platforms: tuple[str, ...]
    per_python: bool  # A compiled wheel per Python version (otherwise one wheel serves every Python).


# mujoco==3.3.7 declares absl-py, etils[epath], glfw, numpy and pyopengl. Tried one by one in a bare
# environment: `import mujoco` needs typing_extensions (mujoco/__init__.py imports it, etils would bring it)
# and, on Linux and Windows, glfw (mujoco.gl_context imports mujoco.glfw unless MUJOCO_GL=disable/egl/osmesa;
# macOS imports mujoco.cgl instead). absl-py, etils and pyopengl are only imported by mujoco's tests, the
# viewer and the EGL/OSMesa contexts. numpy comes with Blender.
BUNDLED: tuple[Bundled, ...] = (
    Bundled("mujoco", ("linux-x64", "macos-arm64", "windows-x64"), per_python=True),
    Bundled("glfw", ("linux-x64", "windows-x64"), per_python=False),
    Bundled("typing-extensions", ("linux-x64", "macos-arm64", "windows-x64"), per_python=False),
)

# What goes into the package, copied to a staging directory first so that stray files in the working tree
# (scratch files, local outputs) never end up in a zip. The manifest's [build] paths_exclude_pattern then
# applies on top (tests, caches, dot-files), so `blender --command extension build` from the repository root
# gives the same content as long as the tree is clean.
PACKAGE_PATHS: tuple[str, ...] = ("__init__.py", "blender_manifest.toml", "walker_addon", "presets")
STAGING = ROOT / "build" / "extension"

# Files every built zip must contain (directories: at least one file under them), and paths it must not.
REQUIRED_MEMBERS: tuple[str, ...] = (
    "__init__.py",
    "blender_manifest.toml",
    "walker_addon/__init__.py",
    "walker_addon/core/",
    "wheels/",
)
# Required as soon as the source tree has files there.
REQUIRED_IF_PRESENT: tuple[str, ...] = ("walker_addon/blender/", "presets/")
FORBIDDEN_PREFIXES: tuple[str, ...] = (
    "tests/",
    "walker_addon/tests/",
    "docs/",
    "benchmarks/",
    "scripts/",
    ".git",
    ".venv",
    ".ci/",
    "dist/",
    "pyproject.toml",
    "uv.lock",
)


class BuildError(RuntimeError):
    pass


def log(msg: str) -> None:
    print(f"build_extension: {msg}", flush=True)


# ----------------------------------------------------------------------------------------------------------
# Pins


@dataclass(frozen=True)
class LockedWheel:
    filename: str
    sha256: str


def locked_wheels(lock_path: Path, name: str) -> tuple[str, dict[str, LockedWheel]]:
    """The single locked version of ``name`` in uv.lock and its wheels by filename."""
    lock = tomllib.loads(lock_path.read_text(encoding="utf-8"))
    entries = [p for p in lock.get("package", []) if p.get("name") == name]
    versions = sorted({p["version"] for p in entries})
    if len(versions) != 1:
        raise BuildError(
            f"uv.lock: expected exactly one locked version of {name}, found {versions or 'none'}"
        )
    wheels: dict[str, LockedWheel] = {}
    for entry in entries:
        for wheel in entry.get("wheels", []):
            filename = wheel["url"].rsplit("/", 1)[-1]
            algo, _, digest = wheel["hash"].partition(":")
            if algo != "sha256":
                raise BuildError(f"uv.lock: unexpected hash type for {filename}: {algo}")
            wheels[filename] = LockedWheel(filename, digest)
    return versions[0], wheels


def project_version(pyproject: Path) -> str:
    data = tomllib.loads(pyproject.read_text(encoding="utf-8"))
    return str(data["project"]["version"])


# ----------------------------------------------------------------------------------------------------------
# Wheels


def sha256_of(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def pip_download(requirement: str, platform: Platform, python_version: str | None, dest: Path) -> set[str]:
    """Download one wheel with pip into ``dest``; returns its file name(s)."""
    # Download into a scratch dir so we know exactly which file pip picked.
    scratch = dest / ".download"
    if scratch.exists():
        shutil.rmtree(scratch)
    scratch.mkdir(parents=True)
    cmd = [
        sys.executable,
        "-m",
        "pip",
        "download",
        "--disable-pip-version-check",
        "--quiet",
        "--only-binary=:all:",
        "--no-deps",
        "--platform",
        platform.pip_platform,
        "--dest",
        str(scratch),
        requirement,
    ]
    if python_version is not None:
        nodot = python_version.replace(".", "")
        cmd += ["--python-version", python_version, "--implementation", "cp", "--abi", f"cp{nodot}"]
    log(
        f"pip download {requirement} for {platform.name}"
        + (f", Python {python_version}" if python_version else "")
    )
    subprocess.run(cmd, check=True)
    got = {p.name for p in scratch.glob("*.whl")}
    if len(got) != 1:
        raise BuildError(
            f"pip download {requirement} ({platform.name}) gave {sorted(got)}, expected one wheel"
        )
    for name in got:
        (scratch / name).replace(dest / name)
    shutil.rmtree(scratch)
    return got


def wheel_matches(filename: str, platform: Platform, python_version: str | None) -> bool:
    """Whether an already downloaded wheel serves ``platform`` (and ``python_version``)."""
    parts = filename[: -len(".whl")].split("-")
    python_tag, _abi, platform_tag = parts[-3:]
    if python_version is not None and python_tag != "cp" + python_version.replace(".", ""):
        return False
    if platform_tag == "any":
        return True
    arch = {"linux-x64": "x86_64", "macos-arm64": "arm64", "windows-x64": "amd64"}[platform.name]
    family = {"linux-x64": "manylinux", "macos-arm64": "macosx", "windows-x64": "win"}[platform.name]
    return any(tag.startswith(family) and tag.endswith("_" + arch) for tag in platform_tag.split("."))


def fetch_wheels(lock_path: Path, offline: bool) -> list[str]:
    """Make ``wheels/`` hold exactly the wheels to bundle (verified against uv.lock); return their names."""
    WHEELS_DIR.mkdir(exist_ok=True)
    wanted: set[str] = set()
    for pkg in BUNDLED:
        version, locked = locked_wheels(lock_path, pkg.name)
        requirement = f"{pkg.name}=={version}"
        targets: list[tuple[Platform, str | None]] = []
        for platform in PLATFORMS:
            if platform.name not in pkg.platforms:
                continue
            if pkg.per_python:
                targets += [(platform, py) for py in PYTHON_VERSIONS]
            else:
                targets.append((platform, None))
        for platform, py in targets:
            candidates = sorted(
                name for name in locked if wheel_matches(name, platform, py) and (WHEELS_DIR / name).is_file()
            )
            # Prefer a wheel already downloaded and verified in an earlier build.
            fresh = [n for n in candidates if sha256_of(WHEELS_DIR / n) == locked[n].sha256]
            if fresh:
                wanted.add(fresh[-1])
                continue
            if offline:
                raise BuildError(
                    f"--offline: no wheel of {requirement} for {platform.name} {py or ''} in wheels/"
                )
            got = pip_download(requirement, platform, py, WHEELS_DIR)
            for name in got:
                if name not in locked:
                    raise BuildError(f"pip downloaded {name}, which uv.lock does not list for {requirement}")
                digest = sha256_of(WHEELS_DIR / name)
                if digest != locked[name].sha256:
                    (WHEELS_DIR / name).unlink()
                    raise BuildError(
                        f"{name}: sha256 {digest} does not match uv.lock ({locked[name].sha256})"
                    )
                wanted.add(name)
    for stale in WHEELS_DIR.glob("*.whl"):
        if stale.name not in wanted:
            log(f"removing stale {stale.name}")
            stale.unlink()
    if any(name.lower().startswith("numpy-") for name in wanted):
        raise BuildError("numpy must never be bundled (Blender ships it)")
    return sorted(wanted)


# ----------------------------------------------------------------------------------------------------------
# Manifest


def toml_list(key: str, items: list[str]) -> str:
    return key + " = [\n" + "".join(f'  "{item}",\n' for item in items) + "]"


def rewrite_manifest(text: str, version: str, platforms: list[str], wheels: list[str]) -> str:
    """Replace the top-level ``version``, ``platforms`` and ``wheels`` keys, keeping comments and order."""

    def sub(pattern: str, replacement: str, source: str) -> str:
        new, count = re.subn(pattern, lambda _m: replacement, source, count=1, flags=re.MULTILINE | re.DOTALL)
        if count != 1:
            raise BuildError(f"blender_manifest.toml: could not find {pattern!r}")
        return new

    text = sub(r'^version = "[^"\n]*"$', f'version = "{version}"', text)
    text = sub(
        r"^platforms = \[[^\]]*\]", "platforms = [" + ", ".join(f'"{p}"' for p in platforms) + "]", text
    )
    text = sub(r"^wheels = \[[^\]]*\]", toml_list("wheels", [f"./wheels/{w}" for w in wheels]), text)
    return text


# ----------------------------------------------------------------------------------------------------------
# Blender's extension tool


def bpy_scripts_dir() -> Path:
    """``bpy/<version>/scripts`` of the installed ``bpy`` wheel, found without importing bpy."""
    spec = importlib.util.find_spec("bpy")
    if spec is None or spec.origin is None:
        raise BuildError(
            "bpy is not installed in this environment (it ships Blender's extension tool); "
            "run through `uv run`, whose default groups include bpy"
        )
    bpy_dir = Path(spec.origin).parent
    found = sorted(bpy_dir.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    if not found:
        raise BuildError(f"blender_ext.py not found under {bpy_dir}")
    return found[-1].parents[3]


def blender_ext(scripts: Path, *args: str) -> None:
    tool = scripts / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"
    cmd = [sys.executable, str(tool), *args]
    log(" ".join(["blender_ext.py", *args]))
    result = subprocess.run(cmd, cwd=ROOT)
    if result.returncode != 0:
        raise BuildError(f"blender_ext.py {args[0]} failed (exit {result.returncode})")


def stage(wheels: list[str]) -> Path:
    """Copy what the package consists of to a clean staging directory; return it."""
    if STAGING.exists():
        shutil.rmtree(STAGING)
    STAGING.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "tests", ".*")
    for rel in PACKAGE_PATHS:
        src = ROOT / rel
        if src.is_dir():
            shutil.copytree(src, STAGING / rel, ignore=ignore)
        elif src.is_file():
            shutil.copy2(src, STAGING / rel)
    (STAGING / "wheels").mkdir()
    for name in wheels:
        shutil.copy2(WHEELS_DIR / name, STAGING / "wheels" / name)
    return STAGING


def check_zip(path: Path, platform: str, wheels: list[str]) -> None:
    with zipfile.ZipFile(path) as zf:
        names = zf.namelist()
    required = list(REQUIRED_MEMBERS)
    required += [d for d in REQUIRED_IF_PRESENT if any(f.is_file() for f in (ROOT / d).rglob("*"))]
    for required_path in required:
        if not any(n == required_path or n.startswith(required_path) for n in names):
            raise BuildError(f"{path.name}: missing {required_path}")
    for name in names:
        if name.startswith(FORBIDDEN_PREFIXES) or "/tests/" in name or "__pycache__" in name:
            raise BuildError(f"{path.name}: must not contain {name}")
    inside = sorted(
        n.removeprefix("wheels/") for n in names if n.startswith("wheels/") and n.endswith(".whl")
    )
    target = next(p for p in PLATFORMS if p.name == platform)
    expected = sorted(w for w in wheels if wheel_matches(w, target, None))
    if inside != expected:
        raise BuildError(f"{path.name}: wheels {inside}, expected {expected}")
    if any(n.startswith("wheels/numpy") for n in names):
        raise BuildError(f"{path.name}: bundles numpy")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output-dir", type=Path, default=DEFAULT_DIST, help="where the zips go (dist/)")
    parser.add_argument("--offline", action="store_true", help="do not download; use the wheels in wheels/")
    parser.add_argument(
        "--check-manifest",
        action="store_true",
        help="only check that blender_manifest.toml lists what uv.lock pins (needs wheels/); exit 1 if not",
    )
    args = parser.parse_args(argv)

    try:
        version = project_version(ROOT / "pyproject.toml")
        wheels = fetch_wheels(ROOT / "uv.lock", offline=args.offline or args.check_manifest)
        old = MANIFEST.read_text(encoding="utf-8")
        new = rewrite_manifest(old, version, [p.name for p in PLATFORMS], wheels)
        if new != old:
            if args.check_manifest:
                log("blender_manifest.toml is out of date: run scripts/build_extension.py and commit it")
                return 1
            MANIFEST.write_text(new, encoding="utf-8")
            log("blender_manifest.toml updated (commit it)")
        if args.check_manifest:
            return 0

        manifest = tomllib.loads(new)
        out: Path = args.output_dir.resolve()
        out.mkdir(parents=True, exist_ok=True)
        for old_zip in out.glob(f"{manifest['id']}-*.zip"):
            old_zip.unlink()

        scripts = bpy_scripts_dir()
        tags = scripts / "modules" / "_bpy_internal" / "extensions" / "tags.py"
        tag_args = [f"--valid-tags={tags}"] if tags.is_file() else []
        source = stage(wheels)
        blender_ext(
            scripts,
            "build",
            "--source-dir",
            str(source),
            "--output-dir",
            str(out),
            "--split-platforms",
            *tag_args,
        )

        failures = 0
        for platform in manifest["platforms"]:
            zip_path = out / f"{manifest['id']}-{manifest['version']}-{platform.replace('-', '_')}.zip"
            if not zip_path.is_file():
                log(f"MISSING {zip_path.name}")
                failures += 1
                continue
            blender_ext(scripts, "validate", *tag_args, str(zip_path))
            check_zip(zip_path, platform, wheels)
            log(
                f"OK {zip_path.relative_to(out.parent) if out.parent in zip_path.parents else zip_path}: "
                f"{zip_path.stat().st_size / 1e6:.1f} MB"
            )
        return 1 if failures else 0
    except (BuildError, subprocess.CalledProcessError) as exc:
        log(f"error: {exc}")
        return 1


if __name__ == "__main__":
    sys.exit(main())
