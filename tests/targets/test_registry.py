"""The target registry: the built-in order, what derives from it, and a target added from
outside the package exactly as symkin/targets/README.md says (a module defining ``TARGET``,
registered with ``symkin.targets.register``), found by ``--emit``'s help, ``derive`` and
``check``."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import pytest

from symkin import targets
from symkin.cli import main
from symkin.errors import SymkinError
from symkin.verify.check import CHECK_TARGETS

_TOY = textwrap.dedent('''
    """A toy target: <robot>.toy, the number of driven wheels, read back by check."""

    from pathlib import Path

    import numpy as np

    from symkin.targets.base import Comparison, Target
    from symkin.targets.render import provenance

    RAN = []  # the robots the runner compared (the test reads it)


    class ToyRunner:
        name = "toy"
        functions = False  # no generated functions: one row of its own

        def __init__(self, model, path):
            self.model, self.path = model, path

        def comparisons(self):
            RAN.append(self.model.robot.name)
            got = float(self.path.read_text().split()[-1])
            return [Comparison("toy: driven wheels", np.array([got]),
                               np.array([float(len(self.model.speeds))]), 0.0)]


    class ToyTarget(Target):
        name = "toy"
        summary = "the number of driven wheels"
        reserved = (("a name of the toy target", frozenset({"toyname"})),)

        def files(self, lowered, options):
            model = lowered.model
            info = provenance(model)
            text = (f"# Generated from {info['source']} (sha256 {info['digest']})\\n"
                    f"driven {len(model.speeds)}\\n")
            return [(f"{model.robot.name}.toy", text)]

        def check_file(self, robot_name):
            return f"{robot_name}.toy"

        def runners(self, model, path, folder, notices):
            return [ToyRunner(model, path)]


    TARGET = ToyTarget()
''')


@pytest.fixture
def toy(tmp_path, monkeypatch):
    """The toy target's package on sys.path, registered; unregistered afterwards."""
    package = tmp_path / "packages" / "toy_target"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text(_TOY)
    monkeypatch.syspath_prepend(str(tmp_path / "packages"))
    targets.register("toy", "toy_target", check=len(CHECK_TARGETS))
    yield sys.modules.get("toy_target")
    targets.base.unregister("toy")
    sys.modules.pop("toy_target", None)


def test_the_built_in_targets_in_their_order():
    assert list(targets.TARGETS) == ["numpy", "latex", "markdown", "c", "casadi", "mjcf", "ros2"]
    assert tuple(CHECK_TARGETS) == ("numpy", "casadi", "c", "mjcf")
    assert targets.CHECK_DEFAULT == "numpy,casadi,c,mjcf"
    assert "numpy,latex,markdown,c,casadi,mjcf,ros2" in targets.emit_help()
    for name in targets.TARGETS:
        target = targets.TARGETS[name]
        assert target.name == name
        # a target check runs says which file it reads back, and only those do
        assert (target.check_file("bot") is not None) == (name in CHECK_TARGETS)


def test_a_registered_target_is_in_the_help_in_derive_and_in_check(toy, tmp_path, capsys):
    assert "toy" in targets.emit_help() and "toy" in targets.check_help()
    # the commands' own help, as a user reads it
    for command, listed in (("derive", "numpy,latex,markdown,c,casadi,mjcf,ros2,toy"),
                            ("check", targets.check_default())):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        assert "toy" in listed and listed in " ".join(capsys.readouterr().out.split())
    assert "toy" in targets.TARGETS and "toy" in CHECK_TARGETS
    assert targets.parse_targets("all")[-1] == "toy"

    out = tmp_path / "out"
    assert main(["derive", "diffdrive", "--emit", "toy", "--out", str(out), "-q"]) == 0
    written = out / "diffdrive" / "diffdrive.toy"
    assert capsys.readouterr().out.splitlines() == [str(written)]
    assert written.read_text().endswith("driven 2\n")

    assert main(["check", "diffdrive", "--targets", "toy", "--samples", "2", "-q"]) == 0
    table = capsys.readouterr().out
    assert "toy: driven wheels" in table and "all 1 checks pass" in table
    # the generated file read back, its provenance checked like every target's
    assert main(["check", "diffdrive", "--targets", "toy", "--generated", str(out), "-q"]) == 0
    assert sys.modules["toy_target"].RAN == ["diffdrive", "diffdrive"]
    written.write_text(written.read_text().replace("driven 2", "driven 3"))
    assert main(["check", "diffdrive", "--targets", "toy", "--generated", str(out), "-q"]) == 1
    assert "FAIL" in capsys.readouterr().out


def test_a_registered_target_reserves_its_names(toy):
    from symkin.description.names import check_identifier

    assert check_identifier("toyname") == "'toyname' is reserved: a name of the toy target"
    targets.base.unregister("toy")
    assert check_identifier("toyname") is None


def test_the_built_in_targets_reserved_names_are_the_descriptions():
    """Each target's groups (read from its folder) are refused by the description's check."""
    from symkin.description.names import RESERVED_GROUPS

    for name in targets.TARGETS:
        for group in targets.TARGETS[name].reserved:
            assert group in RESERVED_GROUPS
    assert [w for w, _ in targets.TARGETS["c"].reserved][0] == "a C keyword"


def test_an_unknown_target_names_the_registered_ones(toy):
    with pytest.raises(SymkinError,
                       match="available: numpy, latex, markdown, c, casadi, mjcf, ros2, toy"):
        targets.parse_targets("nope")


def test_a_target_module_must_define_the_registered_name(tmp_path, monkeypatch):
    (tmp_path / "misnamed.py").write_text(_TOY)
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        with pytest.raises(SymkinError, match="named 'toy', registered as 'other'"):
            targets.register("other", "misnamed")
        assert "other" not in targets.TARGETS
    finally:
        sys.modules.pop("misnamed", None)


def test_a_target_folder_with_its_target_toml_is_found_without_importing_it(tmp_path):
    """A built-in target is its folder alone: ``discover`` reads each folder's
    ``target.toml`` (the built-in ones are found the same way), in ``order``."""
    for name, toml in (("late", "order = 20\n"), ("early", "order = 10\ncheck = 5\n")):
        (tmp_path / name).mkdir()
        (tmp_path / name / "__init__.py").write_text("raise ImportError('imported')\n")
        (tmp_path / name / "target.toml").write_text(toml)
    (tmp_path / "not_a_target").mkdir()  # no target.toml: not a target
    found = targets.base.discover(tmp_path, "plugins")
    assert list(found.values()) == [targets.base.Entry("early", "plugins.early", 5),
                                    targets.base.Entry("late", "plugins.late", None)]
    built_in = targets.base.discover(Path(targets.base.__file__).parent, "symkin.targets")
    assert list(built_in) == list(targets.TARGETS)[:7]


@pytest.mark.parametrize("toml", ["check = 1\n", "order = 'first'\n", "order = [\n"])
def test_a_broken_target_toml_is_one_line_naming_the_file(tmp_path, toml):
    (tmp_path / "toy").mkdir()
    (tmp_path / "toy" / "target.toml").write_text(toml)
    with pytest.raises(SymkinError, match=r"toy/target\.toml: not a target's description"):
        targets.base.discover(tmp_path, "plugins")
