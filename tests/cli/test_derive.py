"""``symkin derive``: the files it writes, and its one-line errors."""

import pytest

from tests.cli.conftest import assert_refused, run


def test_derive_writes_every_target_into_robot_folder(capsys, tmp_path):
    code, out, err = run(capsys, "derive", "omni3", "--emit", "all", "--out", str(tmp_path))
    assert code == 0
    assert sorted(p.name for p in (tmp_path / "omni3").iterdir()) == [
        "omni3.h", "omni3.md", "omni3.tex", "omni3.xml", "omni3_casadi.py", "omni3_numpy.py"]
    assert "deriving omni3" in err and "rendering latex" in err
    assert str(tmp_path / "omni3" / "omni3_numpy.py") in out
    # no temporary files are left behind
    assert not list((tmp_path / "omni3").glob(".*"))


def test_derive_angular_speeds(capsys, tmp_path):
    code, _, _ = run(capsys, "derive", "diffdrive", "--emit", "numpy", "--out", str(tmp_path),
                     "--wheel-speed", "angular", "-q")
    assert code == 0
    text = (tmp_path / "diffdrive" / "diffdrive_numpy.py").read_text()
    assert "phidot_left [rad/s]" in text


def test_user_description_path(capsys, tmp_path):
    from symkin.description import preset_path

    path = tmp_path / "mybot.toml"
    path.write_text(preset_path("tricycle").read_text().replace('name = "tricycle"',
                                                                 'name = "mybot"'))
    code, out, _ = run(capsys, "derive", str(path), "--emit", "numpy", "--out",
                       str(tmp_path / "out"), "-q")
    assert code == 0 and (tmp_path / "out" / "mybot" / "mybot_numpy.py").exists()
    code, out, _ = run(capsys, "check", str(path), "--samples", "4", "-q")
    assert code == 0 and "all" in out.splitlines()[-1]


def test_environment_errors_are_one_line_too(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    code, _, err = run(capsys, "derive", "diffdrive", "--emit", "numpy", "--out", str(blocker),
                       "-q")
    assert code == 2 and err.count("\n") == 1 and str(blocker) in err
    (tmp_path / "gen" / "diffdrive").mkdir(parents=True)
    code, _, err = run(capsys, "check", "diffdrive", "--generated", str(tmp_path / "gen"), "-q")
    # an empty folder holds no target to check; one named by --targets must be there
    assert code == 2 and err.count("\n") == 1 and "no file of a target check compares" in err
    code, _, err = run(capsys, "check", "diffdrive", "--generated", str(tmp_path / "gen"),
                       "--targets", "numpy", "-q")
    assert code == 2 and "diffdrive_numpy.py: not generated" in err


def test_steered_wheel_on_the_fixed_axle_is_refused_cleanly(capsys, tmp_path):
    from symkin.description import preset_path

    path = tmp_path / "odd.toml"
    path.write_text(preset_path("tricycle").read_text().replace('\nx = "W"', "\nx = 0"))
    code, _, err = run(capsys, "derive", str(path), "-q")
    assert code == 2 and "no regular parametrisation" in err


def test_generated_code_names_the_description_file_not_the_typed_path(capsys, tmp_path):
    from symkin.description import preset_path

    path = tmp_path / "sub" / "mybot.toml"
    path.parent.mkdir()
    path.write_text(preset_path("diffdrive").read_text().replace('name = "diffdrive"',
                                                                 'name = "mybot"'))
    run(capsys, "derive", str(path), "--emit", "numpy,c", "--out", str(tmp_path / "o"), "-q")
    text = (tmp_path / "o" / "mybot" / "mybot_numpy.py").read_text()
    assert "Generated from mybot.toml" in text and str(tmp_path) not in text


@pytest.mark.parametrize(("argv", "message"), [
    (["--out", ""], "--out '': an empty path (name a folder)"),
    (["--out", "afile"], "--out afile: is a file, not a folder"),
    (["--out", "afile/gen"], "--out afile/gen: {tmp}/afile is a file, not a folder"),
    (["--out", "ro"], "--out ro: {tmp}/ro is not writable"),
    (["--out", "ro/gen"], "--out ro/gen: {tmp}/ro is not writable"),
])
def test_a_bad_output_folder_is_refused_before_any_derivation(capsys, places, no_work, argv,
                                                               message):
    assert_refused(capsys, places, ["derive", "diffdrive", *argv], message)


def test_a_file_in_the_place_of_the_robot_folder_is_refused_before_deriving(capsys, places,
                                                                             no_work):
    (places / "adir" / "diffdrive").write_text("")
    assert_refused(capsys, places, ["derive", "diffdrive", "--out", "adir"],
                   "--out adir/diffdrive: is a file, not a folder")
