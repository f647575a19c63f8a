#!/usr/bin/env bash
# Run the test suite inside a real Blender binary (instead of bpy from PyPI).
#
#   scripts/run_in_blender.sh [pytest args...]        # default: tests/blender
#   BLENDER=/path/to/blender scripts/run_in_blender.sh tests/blender -k bake
#
# Blender's bundled Python has numpy but neither pytest nor mujoco. This script installs the pinned test
# dependencies (from uv.lock: the dev group and mujoco's runtime, without numpy) for Blender's own Python into
# build/blender-test-site/<python version>/ with `uv pip install --target` (a one-time download, cached by uv),
# and hands that directory to tests/blender/run_in_blender.py in $WALKER_TEST_SITE. Set WALKER_TEST_SITE
# yourself to use a directory you prepared (it must hold pytest and mujoco for Blender's Python version).
# Exit status: pytest's.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$PWD"
BLENDER="${BLENDER:-blender}"
if ! command -v "$BLENDER" >/dev/null 2>&1; then
    echo "Blender not found: put it on PATH or set BLENDER=/path/to/blender" >&2
    exit 2
fi

if [[ -z "${WALKER_TEST_SITE:-}" ]]; then
    # Blender's own interpreter and its version.
    info="$("$BLENDER" --background --factory-startup --python-expr \
        'import sys; print("WALKER_PY", sys.executable, "%d.%d" % sys.version_info[:2])' 2>/dev/null \
        | awk '$1 == "WALKER_PY" {print $2, $3}')"
    read -r blender_python py_version <<<"$info"
    if [[ -z "${py_version:-}" ]]; then
        echo "could not query Blender's Python version from $BLENDER" >&2
        exit 2
    fi
    WALKER_TEST_SITE="$ROOT/build/blender-test-site/$py_version"
    if [[ ! -f "$WALKER_TEST_SITE/.complete" ]]; then
        echo "installing test dependencies for Blender's Python $py_version into $WALKER_TEST_SITE" >&2
        rm -rf "$WALKER_TEST_SITE"
        mkdir -p "$WALKER_TEST_SITE"
        reqs="$WALKER_TEST_SITE/.requirements.txt"
        # Pinned by uv.lock; numpy is Blender's own, bpy is Blender itself.
        uv export --frozen --no-hashes --no-emit-project --no-default-groups --group dev \
            --python "$py_version" | grep -v -E '^(numpy|bpy)==' >"$reqs"
        if [[ -x "$blender_python" ]]; then
            target_python=(--python "$blender_python")
        else
            target_python=(--python-version "$py_version")
        fi
        uv pip install --quiet --no-deps --target "$WALKER_TEST_SITE" "${target_python[@]}" -r "$reqs"
        touch "$WALKER_TEST_SITE/.complete"
    fi
fi
export WALKER_TEST_SITE

exec "$BLENDER" --background --factory-startup --python-exit-code 1 \
    --python "$ROOT/tests/blender/run_in_blender.py" -- "$@"
