"""Run the test suite inside a real Blender: ``pytest.main`` in Blender's own Python.

Started by ``scripts/run_in_blender.sh``; by hand::

    blender --background --factory-startup --python-exit-code 1 \\
        --python tests/blender/run_in_blender.py -- [pytest args, default: tests/blender]

Blender's Python must be able to import pytest and the project's non-numpy dependencies (mujoco, ...):
Blender ignores PYTHONPATH unless started with ``--python-use-system-env``, so the directory that holds them
is passed in ``$WALKER_TEST_SITE`` (run_in_blender.sh creates it with ``uv pip install --target``, pinned by
uv.lock). numpy is Blender's own.

The process exits with pytest's status (via the ``pytest_exit_status`` plugin in ``.ci/``, which also makes a
crash during Blender's shutdown irrelevant); any error before pytest runs raises, and
``--python-exit-code 1`` turns it into exit status 1.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    if site_dir := os.environ.get("WALKER_TEST_SITE"):
        sys.path.insert(0, site_dir)
    for path in (ROOT / ".ci", ROOT):
        if str(path) not in sys.path:
            sys.path.insert(0, str(path))
    os.chdir(ROOT)
    try:
        import pytest
    except ImportError as exc:
        raise SystemExit(
            f"pytest is not importable in Blender's Python ({sys.executable}): run through "
            "scripts/run_in_blender.sh, or set WALKER_TEST_SITE to a directory holding pytest and mujoco "
            f"for Python {sys.version_info.major}.{sys.version_info.minor} ({exc})"
        ) from exc
    status = pytest.main([*(args or ["tests/blender"]), "-p", "pytest_exit_status"])
    # Only reached when the plugin did not end the process (e.g. a usage error before the session started).
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(int(status))


if __name__ == "__main__":
    main()
