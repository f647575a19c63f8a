"""Command line: ``python -m walker_addon {simulate,replay,model,demo}`` (CONTRACT.md "Command line").

Exit status: 0 the command did its job (a simulation ran to an outcome, whatever the outcome; a replay is
identical), 1 an internal error or a replay that differs, 2 invalid input (one line on stderr, no traceback,
no file written).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

DEFAULT_SCENARIO = {
    "version": 1,
    "walker": {"height_m": 1.75, "mass_kg": 70.0, "sex": "male", "speed_mps": 1.2},
    "start": {"position": [0.0, 0.0], "heading_deg": 0.0},
    "goal": {"position": [12.0, 3.0], "tolerance_m": 0.5},
    "obstacles": [
        {"shape": "box", "center": [5.0, 1.0], "size": [1.0, 2.0, 1.0], "yaw_deg": 20.0},
        {"shape": "cylinder", "center": [8.5, 3.5], "radius": 0.5, "height": 1.2},
    ],
    "max_time_s": 40.0,
    "fps": 30,
    "seed": 0,
}


class UsageError(Exception):
    """Bad input: reported as one line, exit status 2."""


class _Progress:
    """A progress bar on stderr, only when stderr is a terminal."""

    def __init__(self, label: str, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.label = label
        self.t0 = time.perf_counter()

    def __call__(self, frac: float) -> None:
        if not self.enabled:
            return
        width = 30
        n = int(frac * width)
        el = time.perf_counter() - self.t0
        eta = el / frac - el if frac > 0.01 else 0.0
        sys.stderr.write(
            f"\r{self.label} [{'#' * n}{'.' * (width - n)}] {100 * frac:5.1f}%  eta {eta:4.0f} s "
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _check_output(path: str, what: str) -> Path:
    p = Path(path)
    if p.exists() and p.is_dir():
        raise UsageError(f"{what}: {p} is a folder, not a file")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.exists():
        raise UsageError(f"{what}: folder {parent} does not exist")
    if not parent.is_dir():
        raise UsageError(f"{what}: {parent} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"{what}: folder {parent} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise UsageError(f"{what}: {p} exists and is not writable")
    return p


def _check_distinct(paths: list[tuple[str, Path | None]]) -> None:
    """No output may overwrite the scenario it was made from, or another output of the same run."""
    seen: dict[Path, str] = {}
    for what, p in paths:
        if p is None:
            continue
        key = p.resolve()
        if key in seen:
            raise UsageError(f"{what}: {p} is the same file as {seen[key]}")
        seen[key] = what


def _staged(path: Path) -> Path:
    """A temporary name beside ``path`` (same folder: the final rename is atomic), keeping its suffix."""
    return path.with_name(f".{path.stem}.{os.getpid()}.part{path.suffix}")


def cmd_simulate(args: argparse.Namespace) -> int:
    from .core.scenario import ScenarioError, load_scenario, parse_scenario

    try:
        scenario = parse_scenario(DEFAULT_SCENARIO) if args.scenario is None else load_scenario(args.scenario)
    except ScenarioError as e:
        raise UsageError(f"invalid scenario: {e}") from None
    out = _check_output(args.output, "-o/--output")
    summary_path = _check_output(args.summary, "--summary") if args.summary else None
    plot_path = _check_output(args.plot, "--plot") if args.plot else None
    if plot_path is not None and plot_path.suffix.lower() != ".png":
        raise UsageError(f"--plot: the map is written as PNG; give a .png path, got {plot_path.name}")
    src = Path(args.scenario) if args.scenario is not None else None
    _check_distinct(
        [("the scenario", src), ("-o/--output", out), ("--summary", summary_path), ("--plot", plot_path)]
    )

    from .core.metrics import speed_note
    from .core.simulation import Simulation

    sim = Simulation(scenario)
    bar = _Progress("simulating", not args.quiet)
    try:
        result = sim.run(progress=bar)
    finally:
        bar.close()
    assert result is not None
    # write everything to temporary names first, then rename them all: nothing half-written, and no output
    # replaced, if any step fails
    staged: list[tuple[Path, Path]] = []
    try:
        staged.append((result.save(_staged(out)), out))
        if summary_path is not None:
            tmp = _staged(summary_path)
            staged.append((tmp, summary_path))
            tmp.write_text(json.dumps(result.summary, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        if plot_path is not None:
            from .plot import plot_result

            tmp = _staged(plot_path)
            staged.append((tmp, plot_path))
            plot_result(result, tmp)
        for tmp, final in staged:
            os.replace(tmp, final)
    except BaseException as e:
        for tmp, _ in staged:
            tmp.unlink(missing_ok=True)
        if isinstance(e, OSError):
            msg = f"cannot write the outputs ({e.strerror or e}: {e.filename}); nothing written"
            raise UsageError(msg) from None
        raise
    print(json.dumps(result.summary, sort_keys=True))
    if not args.quiet:
        s = result.summary
        where = [f"result: {out}"]
        if summary_path:
            where.append(f"summary: {summary_path}")
        if plot_path:
            where.append(f"map: {plot_path}")
        note = speed_note(s, scenario)
        print(f"{s['status']}: {s['message']}{note} ({', '.join(where)})", file=sys.stderr)
    return 0


def cmd_replay(args: argparse.Namespace) -> int:
    from .core.result import ResultFileError, load_result, replay

    try:
        result = load_result(args.result)
    except ResultFileError as e:
        raise UsageError(str(e)) from None
    rep = replay(result)
    if rep.identical:
        print(
            f"identical: {rep.frames_compared} frames, {result.ctrl.shape[0]} physics steps replayed bit for bit"
        )
        return 0
    print(
        f"differs: first at frame {rep.first_mismatch_frame} of {rep.frames_compared}, "
        f"max |qpos difference| {rep.max_abs_diff:.3e}",
        file=sys.stderr,
    )
    return 1


def cmd_model(args: argparse.Namespace) -> int:
    from .core.character import build_spec
    from .core.scenario import ScenarioError, parse_scenario

    walker = {"height_m": args.height_m, "mass_kg": args.mass_kg, "sex": args.sex}
    try:
        sc = parse_scenario({"version": 1, "walker": walker})
    except ScenarioError as e:
        raise UsageError(str(e)) from None
    spec = build_spec(sc.walker)
    spec.compile()
    xml = spec.to_xml()
    if args.output:
        p = _check_output(args.output, "-o/--output")
        tmp = _staged(p)
        try:
            tmp.write_text(xml, encoding="utf-8")
            tmp.replace(p)
        except OSError as e:
            tmp.unlink(missing_ok=True)
            raise UsageError(f"-o/--output: cannot write {p} ({e.strerror or e})") from None
        print(f"wrote {p}", file=sys.stderr)
    else:
        sys.stdout.write(xml)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    """The built-in default scene: simulate, write result, summary and map into a folder."""
    outdir = Path(args.outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    scen = outdir / "scenario.json"
    scen.write_text(json.dumps(DEFAULT_SCENARIO, indent=2) + "\n", encoding="utf-8")
    ns = argparse.Namespace(
        scenario=str(scen),
        output=str(outdir / "result.npz"),
        summary=str(outdir / "summary.json"),
        plot=str(outdir / "map.png"),
        quiet=args.quiet,
    )
    rc = cmd_simulate(ns)
    made = ["scenario.json", "result.npz", "summary.json", "map.png"]
    if not args.no_blender:
        made += _blender_demo(outdir)
    print(f"demo written to {outdir.resolve()}: {', '.join(made)}", file=sys.stderr)
    return rc


def _blender_demo(outdir: Path) -> list[str]:
    """The same scene in Blender, headless: character, target, obstacles, baked walk; .blend, GLB, FBX."""
    import importlib.util
    import subprocess

    script = Path(__file__).resolve().parent.parent / "scripts" / "demo_blend.py"
    if importlib.util.find_spec("bpy") is None or not script.is_file():
        print("bpy is not installed here: skipped the Blender part of the demo", file=sys.stderr)
        return []
    p = subprocess.run([sys.executable, str(script), "--out", str(outdir)], check=False)
    if p.returncode != 0:
        raise RuntimeError(f"the Blender demo ({script.name}) failed with exit status {p.returncode}")
    return [f.name for f in sorted(outdir.iterdir()) if f.suffix in (".blend", ".glb", ".fbx")]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _float(s: str) -> float:
    try:
        return float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {s!r}") from None


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="python -m walker_addon", description="Physically simulated walking (no Blender needed)."
    )
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("simulate", help="simulate a scenario and write the result")
    s.add_argument("scenario", nargs="?", help="scenario JSON (omit for the built-in default scene)")
    s.add_argument("-o", "--output", required=True, help="result NPZ to write")
    s.add_argument("--summary", help="also write the summary JSON here")
    s.add_argument("--plot", help="also draw a top-down map (PNG) here")
    s.add_argument("--quiet", action="store_true", help="no progress bar or messages on stderr")
    s.set_defaults(func=cmd_simulate)
    r = sub.add_parser("replay", help="re-run a result from what it records; exit 0 only if identical")
    r.add_argument("result")
    r.set_defaults(func=cmd_replay)
    m = sub.add_parser("model", help="write the MJCF of a walker")
    m.add_argument("-o", "--output")
    m.add_argument("--height-m", type=_float, default=1.75)
    m.add_argument("--mass-kg", type=_float, default=70.0)
    m.add_argument("--sex", default="male")
    m.set_defaults(func=cmd_model)
    d = sub.add_parser("demo", help="simulate the built-in default scene into a folder")
    d.add_argument("outdir", nargs="?", default="out/demo")
    d.add_argument("--quiet", action="store_true")
    d.add_argument("--no-blender", action="store_true", help="only the simulation, not the Blender scene")
    d.set_defaults(func=cmd_demo)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except UsageError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # an internal error: one line, and the traceback only on request
        import os
        import traceback

        if os.environ.get("WALKER_DEBUG"):
            traceback.print_exc()
        print(f"internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
