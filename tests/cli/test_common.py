"""The shared parent parsers: every command keeps its options, each option is declared once,
the URDF options appear (under one heading) only where a robot is read."""

import argparse
import ast
from pathlib import Path

import symkin.cli
from symkin.cli import build_parser

URDF = ["--base", "--castor", "--driven", "--name", "--package-dir", "--steered", "--swedish",
        "--wheel-order", "--xacro-arg"]
# each command's options and positionals (in order), as the parser had them before the split
OPTIONS = {
    "list": ([], []),
    "import": (["--out", "--quiet", *URDF], ["robot"]),
    "show": (["--misaligned", "--wheel-speed", *URDF], ["robot"]),
    "derive": (["--emit", "--out", "--precision", "--quiet", "--ros-distro", "--wheel-speed",
                *URDF],
               ["robot"]),
    "simulate": (["--T", "--csv", "--dt", "--engine", "--hold-heading", "--ik", "--integrator",
                  "--misalign-spread", "--model", "--neglect-misalignment", "--plot",
                  "--primitive", "--quiet", "--samples", "--scheduler", "--seed", "--set",
                  "--start", "--swedish-contact", "--trajectory", "--workers", *URDF],
                 ["robot"]),
    "calibrate": (["--counter-bits", "--counts-per-rev", "--csv", "--fit", "--joint-topic",
                   "--max-offset", "--model", "--out", "--params", "--plan", "--plot",
                   "--pose-topic", "--quiet", "--side", "--speed",
                   "--time-offset", "--window", *URDF], ["robot", "log"]),
    "paper": (["--model", "--out", "--quiet", "--scheduler", "--start", "--swedish-contact",
               "--workers"], []),
    "verify-doc": (["--quiet", "--robot", *URDF], ["files"]),
    "check": (["--generated", "--quiet", "--samples", "--seed", "--targets", "--wheel-speed",
               *URDF], ["robot"]),
}


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_every_command_keeps_its_options():
    commands = _commands()
    assert list(commands) == list(OPTIONS)
    for name, command in commands.items():
        options = sorted(a.option_strings[-1] for a in command._actions
                         if a.option_strings and a.dest != "help")
        positionals = [a.dest for a in command._actions if not a.option_strings]
        assert (options, positionals) == (sorted(OPTIONS[name][0]), OPTIONS[name][1]), name


def test_the_urdf_options_are_one_group_shown_only_where_a_robot_is_read():
    for name, command in _commands().items():
        groups = [g for g in command._action_groups if g.title.startswith("URDF/xacro input")]
        reads_a_robot = "robot" in {a.dest for a in command._actions}
        assert len(groups) == reads_a_robot, name
        if groups:
            assert sorted(a.option_strings[0] for a in groups[0]._group_actions) == URDF
            assert "URDF/xacro input (see 'symkin import'):" in command.format_help()


# options whose meaning is each command's own (a file or a folder, another default)
PER_COMMAND = {"--out", "--csv", "--plot", "--samples", "--seed"}


def test_each_option_is_declared_once_in_the_source():
    declared: list[str] = []
    for path in Path(symkin.cli.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "add_argument":
                first = node.args[0]
                declared.append(first.value if isinstance(first, ast.Constant) else "?")
    options = [d for d in declared if d.startswith("-") and d not in PER_COMMAND]
    assert len(options) == len(set(options)), sorted(options)
    assert {"-q", "--wheel-speed", "--model", "--xacro-arg"} <= set(options)


def test_the_targets_are_the_registries():
    from symkin.targets import TARGETS
    from symkin.verify.check import CHECK_TARGETS

    commands = _commands()
    assert f"({','.join(TARGETS)})" in " ".join(commands["derive"].format_help().split())
    assert f"(default {','.join(CHECK_TARGETS)};" in " ".join(
        commands["check"].format_help().split())
