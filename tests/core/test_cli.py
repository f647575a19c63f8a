import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "walker_addon", *args],
        cwd=cwd or ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_simulate_writes_result_summary_plot_and_prints_summary(tmp_path):
    sc = tmp_path / "s.json"
    sc.write_text(json.dumps({"version": 1, "goal": {"position": [1.5, 0.0]}, "max_time_s": 4}))
    out, summ, png = tmp_path / "r.npz", tmp_path / "s.out.json", tmp_path / "m.png"
    p = run("simulate", str(sc), "-o", str(out), "--summary", str(summ), "--plot", str(png), "--quiet")
    assert p.returncode == 0, p.stderr
    line = json.loads(p.stdout.strip().splitlines()[-1])
    assert line["status"] in ("reached", "fell", "timeout")
    assert json.loads(summ.read_text())["status"] == line["status"]
    assert out.stat().st_size > 1000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    r = run("replay", str(out))
    assert r.returncode == 0, r.stderr


def test_simulate_says_when_the_asked_speed_is_faster_than_the_character_walks(tmp_path):
    """1.6 m/s asked of a 1.4 m character (its fastest set point is ~1.37 m/s): the walk goes at that one and
    the status line says so; at 1.0 m/s it says nothing of the kind."""
    for speed, said in ((1.6, True), (1.0, False)):
        sc = tmp_path / f"s{speed}.json"
        doc = {"version": 1, "walker": {"height_m": 1.4, "mass_kg": 45, "speed_mps": speed}, "max_time_s": 2}
        sc.write_text(json.dumps(doc))
        p = run("simulate", str(sc), "-o", str(tmp_path / f"r{speed}.npz"))
        assert p.returncode == 0, p.stderr
        line = p.stderr.strip().splitlines()[-1]
        assert ("speed set point held to" in line and "asked for 1.60" in line) == said, line
        assert "it walked at" not in line, line  # a 2 s walk has no mean speed (it is taken after 3 s)


@pytest.mark.parametrize(
    "content, needle",
    [
        ("not json", "not valid JSON"),
        ('{"version": 1, "walker": {"height_m": 9}}', "walker.height_m"),
        ('{"version": 1, "pushes": [{"time_s": 1, "body": "wing"}]}', "pushes[0].body"),
        ('{"version": 7}', "version"),
        ('{"version": 1, "obstacles": [{"shape": "box", "center": [0, 0], "size": [1, NaN, 1]}]}', "NaN"),
    ],
)
def test_invalid_scenario_exit_2_one_line_no_file(tmp_path, content, needle):
    sc = tmp_path / "bad.json"
    sc.write_text(content)
    out = tmp_path / "r.npz"
    p = run("simulate", str(sc), "-o", str(out), "--summary", str(tmp_path / "s.json"))
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in p.stderr
    assert list(tmp_path.iterdir()) == [sc]


def test_outputs_never_overwrite_the_scenario_or_each_other(tmp_path):
    sc = tmp_path / "s.json"
    text = json.dumps({"version": 1, "max_time_s": 0.5})
    sc.write_text(text)
    for args, needle in (
        (["-o", str(sc)], "-o/--output"),
        (["-o", str(tmp_path / "r.npz"), "--summary", str(sc)], "--summary"),
        (["-o", str(tmp_path / "r.npz"), "--summary", str(tmp_path / "r.npz")], "same file as -o/--output"),
    ):
        p = run("simulate", str(sc), *args, "--quiet")
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2 and len(lines) == 1 and needle in lines[0], p.stderr
        assert sc.read_text() == text and sorted(tmp_path.iterdir()) == [sc]


def test_an_output_that_cannot_be_written_leaves_nothing(tmp_path, monkeypatch, capsys):
    """Writing the map fails after the result and the summary are written (a full disk): neither is left
    behind (everything is staged, then renamed together), an earlier result is kept as it was, exit 2."""
    import walker_addon.plot
    from walker_addon.__main__ import main

    def full_disk(result, path):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(walker_addon.plot, "plot_result", full_disk)
    sc = tmp_path / "s.json"
    sc.write_text(json.dumps({"version": 1, "max_time_s": 0.5}))
    out = tmp_path / "r.npz"
    out.write_bytes(b"an earlier result")
    args = ["simulate", str(sc), "-o", str(out), "--summary", str(tmp_path / "x.json")]
    rc = main([*args, "--plot", str(tmp_path / "m.png"), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and "nothing written" in err and len(err.strip().splitlines()) == 1, err
    assert out.read_bytes() == b"an earlier result" and sorted(tmp_path.iterdir()) == [out, sc]
    p = run("simulate", str(sc), "-o", str(out), "--summary", str(sc / "x.json"), "--quiet")
    assert p.returncode == 2 and "is a file, not a folder" in p.stderr, p.stderr


def test_missing_file_and_bad_replay_input(tmp_path):
    p = run("simulate", str(tmp_path / "nope.json"), "-o", str(tmp_path / "r.npz"))
    assert p.returncode == 2 and "not found" in p.stderr
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"junk")
    p = run("replay", str(junk))
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1


def test_model_command_writes_mjcf(tmp_path):
    p = run("model", "-o", str(tmp_path / "w.xml"), "--height-m", "1.6", "--mass-kg", "55", "--sex", "female")
    assert p.returncode == 0, p.stderr
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(tmp_path / "w.xml"))
    assert m.nu == 20 and abs(sum(m.body_mass) - 55) < 1e-3  # MJCF text keeps 6 significant digits
    p = run("model", "--height-m", "3")
    assert p.returncode == 2 and "height_m" in p.stderr


def test_import_without_bpy():
    code = "import sys, walker_addon, walker_addon.core.simulation; assert 'bpy' not in sys.modules"
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0
