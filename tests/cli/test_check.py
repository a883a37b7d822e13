"""``symkin check``: the table, and a broken target named."""

import numpy as np
import pytest

from symkin.verify import check as check_module
from tests.cli.conftest import run


def test_check_passes_and_prints_a_table(capsys):
    code, out, _ = run(capsys, "check", "ackermann", "--samples", "5", "--seed", "7", "-q")
    assert code == 0
    assert "fk_global" in out and "FK(IK(xi)) = xi" in out and "FAIL" not in out


def test_check_fails_naming_function_and_target_when_a_target_is_broken(capsys, monkeypatch):
    original = check_module.numpy_target

    def broken(model, generated):
        module = original(model, generated)
        good = module.fk_global
        module.fk_global = lambda pose, u, params=None: good(pose, u, params) * (1 + 1e-9)
        return module

    monkeypatch.setattr(check_module, "numpy_target", broken)
    code, out, _ = run(capsys, "check", "mecanum", "--samples", "3", "-q")
    assert code == 1
    assert "fk_global (numpy)" in out.splitlines()[-1]
    fk_line = next(line for line in out.splitlines() if line.split()[0] == "fk_global")
    assert "FAIL" in fk_line


@pytest.mark.parametrize(("target", "runner"), [("casadi", "CasadiRunner"), ("c", "CRunner")])
def test_check_names_a_broken_casadi_or_c_target(capsys, monkeypatch, target, runner):
    from symkin.targets.c.runner import CRunner
    from symkin.targets.casadi.runner import CasadiRunner

    cls = {"CasadiRunner": CasadiRunner, "CRunner": CRunner}[runner]

    original = cls.call

    def broken(self, spec, args, params, prepared=False):
        status, value = original(self, spec, args, params, prepared=prepared)
        return status, value * (1 + 1e-8) if spec.name == "dfdu" else value

    monkeypatch.setattr(cls, "call", broken)
    code, out, _ = run(capsys, "check", "diffdrive", "--samples", "3", "-q")
    assert code == 1 and f"dfdu ({target})" in out.splitlines()[-1]


def test_check_fails_a_nan_and_does_not_pass_it(capsys, monkeypatch):
    from symkin.targets.numpy.runner import NumpyRunner

    original = NumpyRunner.call

    def nan_fk(self, spec, args, params, prepared=False):
        status, value = original(self, spec, args, params, prepared=prepared)
        return status, value * np.nan if spec.name == "fk_global" else value

    monkeypatch.setattr(NumpyRunner, "call", nan_fk)
    code, out, _ = run(capsys, "check", "diffdrive", "--samples", "2", "--targets", "numpy",
                       "-q")
    assert code == 1 and "fk_global (numpy)" in out.splitlines()[-1]


def test_check_passes_on_a_calibrated_description(capsys, tmp_path):
    from tests.conftest import calibrated_diffdrive

    code, out, err = run(capsys, "check", str(calibrated_diffdrive(tmp_path)), "--samples", "4")
    assert code == 0, err
    assert "checks pass" in out


def test_check_refuses_generated_files_with_the_nominal_defaults(capsys, tmp_path):
    """The files of the uncalibrated description are stale once [calibration] is added."""
    from tests.conftest import calibrated_diffdrive

    path = calibrated_diffdrive(tmp_path, "")
    assert run(capsys, "derive", str(path), "--emit", "numpy", "--out",
               str(tmp_path / "gen"))[0] == 0
    generated = tmp_path / "gen" / "diffdrive" / "diffdrive_numpy.py"
    stale = generated.read_text()
    calibrated_diffdrive(tmp_path)
    assert run(capsys, "derive", str(path), "--emit", "numpy", "--out",
               str(tmp_path / "gen"))[0] == 0
    fresh = generated.read_text()
    # the stale module with the calibrated file's digest: only its defaults differ
    digest = fresh.split("(sha256 ")[1][:16]
    old = stale.split("(sha256 ")[1][:16]
    generated.write_text(stale.replace(old, digest))
    code, _, err = run(capsys, "check", str(path), "--targets", "numpy", "--generated",
                       str(tmp_path / "gen"), "--samples", "2")
    assert code == 2 and "the numpy target's default for L is 0.4" in err, err
