"""Every value the description's checks accept gives files that load: at the bounds of the
radius (``MIN_RADIUS``, ``LENGTH_LIMIT``), of the lengths and of the physics values, through
the command line: ``derive --emit all`` exits 0, MuJoCo loads the MJCF (and steps it),
``check`` passes every row (the C header compiles in it); a value beyond a bound is refused in
one line naming the field, with nothing written."""

import re

import numpy as np
import pytest

from symkin.cli import main
from symkin.description import preset_path
from symkin.description.domain import LENGTH_LIMIT, MIN_RADIUS
from tests.conftest import require_module


def _description(tmp_path, preset: str, values: dict[str, float], physics: str = "",
                 wheel: str = ""):
    """``preset`` with the parameters in ``values`` set, the lines of ``physics`` in its
    [physics] table and ``wheel`` (``key = value, ...``) as its first wheel's physics table,
    as tmp_path/<preset>.toml."""
    text = preset_path(preset).read_text()
    for name, value in values.items():
        text, count = re.subn(rf"(\[parameters\.{name}\]\nvalue = )[^\n]+", rf"\g<1>{value!r}",
                              text)
        assert count == 1, name
    for line in physics.splitlines():  # over the preset's own value, or added
        key = line.split()[0]
        text, count = re.subn(rf"(?m)^{key} = [^\n]+$", line, text)
        if not count:
            text, count = re.subn(r"\[physics\]\n", f"[physics]\n{line}\n", text)
        assert count == 1, key
    if wheel:  # the first wheel's physics table
        text, count = re.subn(r'(radius = "r"\n)', rf"\g<1>physics = {{ {wheel} }}\n", text,
                              count=1)
        assert count == 1
    path = tmp_path / f"{preset}.toml"
    path.write_text(text)
    return path


CASES = [
    # the smallest radius: a wheel of 1 um, whose inertia m r^2 / 2 was written as 0
    ("diffdrive", {"r": MIN_RADIUS}, "", ""),
    ("omni3", {"r": MIN_RADIUS}, "", ""),  # rollers, their inertia 1e-13 kg m^2
    ("ackermann", {"r": MIN_RADIUS}, "", ""),  # steered: knuckles
    # the largest: its chassis' A + B = C lost in the rounding to 9 digits
    ("ackermann", {"r": LENGTH_LIMIT}, "", ""),
    ("omni3", {"r": LENGTH_LIMIT, "L": LENGTH_LIMIT}, "", ""),
    # a track 1e10 times the wheel radius, and a 1 um track
    ("diffdrive", {"r": MIN_RADIUS, "L": LENGTH_LIMIT}, "", ""),
    ("diffdrive", {"r": MIN_RADIUS, "L": MIN_RADIUS}, "", ""),
    # physics values at the smallest and largest the checks accept (positive, |v| <= 1e30):
    # floored (a chassis box 1e-30 m wide was a geom of size 0), not written 0
    ("diffdrive", {}, "inertia_z = 1e-30\n", ""),
    ("diffdrive", {}, "inertia_z = 1e30\nmass = 1e30\n", ""),
    ("diffdrive", {}, "footprint_width = 1e-30\ntorque_limit = 1e-30\n", ""),
    ("mecanum", {"r": MIN_RADIUS}, "mass = 1e-20\n", ""),
    ("omni3", {}, "", "width = 1e-30, mass = 1e-30"),  # a hub of size 0
]
ROLLERS = [2, 64]  # the fewest and the most rollers a Swedish wheel may have


@pytest.mark.parametrize(("preset", "values", "physics", "wheel"), CASES, ids=[
    "-".join([p] + [f"{k}={v:g}" for k, v in v.items()] + ph.split()[::3] + w.split()[:1])
    for p, v, ph, w in CASES])
def test_values_at_the_bounds_give_files_that_load_and_check(tmp_path, capsys, preset, values,
                                                             physics, wheel):
    mujoco = require_module("mujoco")
    path = _description(tmp_path, preset, values, physics, wheel)
    out = tmp_path / "out"
    assert main(["derive", str(path), "--emit", "all", "--out", str(out), "-q"]) == 0
    mj = mujoco.MjModel.from_xml_path(str(out / preset / f"{preset}.xml"))
    data = mujoco.MjData(mj)
    mujoco.mj_step(mj, data, 20)
    assert np.all(np.isfinite(data.qpos))
    capsys.readouterr()
    code = main(["check", str(path), "--generated", str(out), "--samples", "5", "-q"])
    table = capsys.readouterr().out
    assert code == 0 and "FAIL" not in table and table.rstrip().endswith("checks pass"), table


@pytest.mark.parametrize("rollers", ROLLERS)
def test_the_fewest_and_the_most_rollers_load(tmp_path, capsys, rollers):
    mujoco = require_module("mujoco")
    path = _description(tmp_path, "omni3", {"r": MIN_RADIUS}, wheel=f"rollers = {rollers}")
    out = tmp_path / "out"
    assert main(["derive", str(path), "--emit", "mjcf", "--out", str(out), "-q"]) == 0
    mj = mujoco.MjModel.from_xml_path(str(out / "omni3" / "omni3.xml"))
    assert mj.nbody == 1 + 1 + 3 + rollers + 2 * 12  # world, chassis, hubs, rollers


@pytest.mark.parametrize(("values", "message"), [
    ({"r": MIN_RADIUS / 2}, "wheels[0] (left).radius: must be positive (at least 1e-06 m), "
     "got 5e-07 m"),
    ({"r": 2 * LENGTH_LIMIT}, "parameters.r: 20000 m is not a length a wheeled robot has "
     "(at most 10000 m)"),
    ({"L": 2 * LENGTH_LIMIT}, "parameters.L: 20000 m is not a length a wheeled robot has "
     "(at most 10000 m)"),
])
def test_values_beyond_the_bounds_are_refused_in_one_line(tmp_path, capsys, values, message):
    path = _description(tmp_path, "diffdrive", values)
    code = main(["derive", str(path), "--emit", "all", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and err == f"symkin: error: {path}: {message}\n"
    assert not (tmp_path / "out").exists()


def test_check_never_names_its_temporary_folder(capsys, monkeypatch):
    """An MJCF MuJoCo refuses, rendered by check itself: the line names the file and the
    description, not /tmp/symkin-check-*/ (which is gone when the user reads it)."""
    require_module("mujoco")
    import symkin.targets.mjcf.writer as writer

    monkeypatch.setattr(writer, "_mass", lambda value: "0")
    assert main(["check", "diffdrive", "--targets", "mjcf", "-q"]) == 2
    err = capsys.readouterr().err
    assert "symkin-check-" not in err
    assert err.startswith("symkin: error: diffdrive.xml (rendered from ") and \
        "): MuJoCo cannot load it: Error: mass and inertia of moving bodies must be larger " \
        "than mjMINVAL" in err and len(err.splitlines()) == 1, err


def test_check_names_no_temporary_file_when_the_disk_is_full(capsys, monkeypatch):
    """A full $TMPDIR while check renders: the line says which file, not where it was."""
    import errno

    import symkin.files

    def full(path, data):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(symkin.files, "_write_temporary", full)
    assert main(["check", "diffdrive", "--targets", "numpy", "-q"]) == 2
    err = capsys.readouterr().err
    assert err == "symkin: error: diffdrive_numpy.py (rendered from preset diffdrive): No space " \
        "left on device\n", err
