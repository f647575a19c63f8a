"""pytest plugin: leave the process with pytest's own exit status, skipping interpreter teardown.

Some bpy builds (seen with Blender 4.2) can crash while the interpreter shuts down, after every test has
passed, which would turn a green run red (or, worse, hide pytest's status behind a signal). With this plugin
the status pytest computed is final: after every other plugin's ``pytest_unconfigure`` (the junit XML and the
terminal summary are written by then) the process ends with ``os._exit(status)``.

Also writes the status to ``$WALKER_PYTEST_STATUS_FILE`` when that is set, so a caller can tell pytest's
result from a crash. Load with ``-p pytest_exit_status`` (``.ci`` on ``PYTHONPATH``); used by ``.ci/run`` and
``tests/blender/run_in_blender.py``.
"""

from __future__ import annotations

import logging
import os
import sys

import pytest

_status: int | None = None


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    global _status
    _status = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config: pytest.Config) -> None:
    if _status is None or os.environ.get("WALKER_PYTEST_NO_HARD_EXIT"):
        return
    if path := os.environ.get("WALKER_PYTEST_STATUS_FILE"):
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(f"{_status}\n")
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(_status)
