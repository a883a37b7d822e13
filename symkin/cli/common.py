"""What the commands share: the parent parsers (each option declared here once), reading the
robot argument, deriving it with progress and warnings on stderr."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import symkin.derivation as derivation
from symkin.derivation.model import WHEEL_SPEEDS, KinematicModel
from symkin.description import load_robot
from symkin.description.schema import Robot
from symkin.errors import SymkinError
from symkin.simulate import FORWARD_MODELS, STARTS, SWEDISH_CONTACTS

if TYPE_CHECKING:
    from symkin.urdf import ImportOptions

__all__ = ["Parents", "parents", "Progress", "LazyHelp", "load_robot_argument",
           "import_options", "derive_model", "warn", "ROBOT_HELP"]

ROBOT_HELP = ("a preset name (see 'symkin list'), a .toml description, or a URDF/xacro "
              "file (.urdf, .xacro) imported with the URDF options")


class Progress:
    """Timed progress lines on stderr (none with --quiet): ``with progress.step("x"):``
    prints ``x ... 1.23 s`` (or ``failed``)."""

    def __init__(self, quiet: bool):
        self.quiet = quiet

    def step(self, message: str) -> _Step:
        return _Step(message, self.quiet)


class _Step:
    def __init__(self, message: str, quiet: bool):
        self.message, self.quiet = message, quiet

    def __enter__(self) -> None:
        self.start = time.perf_counter()
        if not self.quiet:
            print(f"{self.message} ...", end="", file=sys.stderr, flush=True)

    def __exit__(self, *exc: object) -> None:
        if not self.quiet:
            status = "failed" if exc[0] else f"{time.perf_counter() - self.start:.2f} s"
            print(f" {status}", file=sys.stderr, flush=True)


def warn(message: str) -> None:
    """``symkin: warning: ...`` on stderr."""
    print(f"symkin: warning: {message}", file=sys.stderr)


class LazyHelp(str):
    """A help text built when ``--help`` prints it, so that what it names (e.g. the targets
    ``check`` can run, from ``symkin.verify``) is not imported at every start. argparse
    expands a help text with ``help % params``: that is where it is built."""

    build: Callable[[], str]

    def __new__(cls, build: Callable[[], str]) -> LazyHelp:
        self = super().__new__(cls, "(built when shown)")  # not empty: argparse shows it
        self.build = build
        return self

    def __mod__(self, params: object) -> str:
        return self.build() % params


@dataclass(frozen=True)
class Parents:
    """The parent parsers: ``quiet`` (-q), ``wheel_speed``, ``model`` (the forward
    kinematics), ``urdf`` (the URDF/xacro import options, one heading), ``robot`` (the
    ROBOT argument with the URDF options), ``physics`` (how a MuJoCo run starts and
    models Swedish wheels) and ``cluster`` (where physics runs by the hundred run: dask)."""

    quiet: argparse.ArgumentParser
    wheel_speed: argparse.ArgumentParser
    model: argparse.ArgumentParser
    urdf: argparse.ArgumentParser
    robot: argparse.ArgumentParser
    physics: argparse.ArgumentParser
    cluster: argparse.ArgumentParser


def _parent() -> argparse.ArgumentParser:
    return argparse.ArgumentParser(add_help=False)


def _urdf_parser() -> argparse.ArgumentParser:
    urdf = _parent()
    group = urdf.add_argument_group("URDF/xacro input (see 'symkin import')")
    group.add_argument("--xacro-arg", action="append", default=[], metavar="NAME:=VALUE",
                       help="a xacro argument (repeatable; the file's <xacro:arg> defaults "
                       "hold for the others)")
    group.add_argument("--package-dir", action="append", default=[], metavar="PACKAGE=DIR",
                       help="where $(find PACKAGE) points (repeatable; there is no ROS "
                       "installation to ask)")
    group.add_argument("--swedish", action="append", default=[], metavar="[JOINT=]ANGLE",
                       help="the wheel on JOINT is a Swedish (mecanum/omni) wheel with roller "
                       "angle gamma, e.g. front_left_wheel_joint=-45deg; ANGLE alone: every "
                       "wheel, in the mecanum X pattern (front-left and rear-right -ANGLE, the "
                       "others +ANGLE; 0 for omniwheels) (repeatable)")
    group.add_argument("--driven", metavar="JOINT,...",
                       help="the driven wheel joints (default: those the file's ros2_control "
                       "or transmissions actuate, or every wheel if it says nothing)")
    group.add_argument("--steered", metavar="JOINT,...",
                       help="vertical-axis joints that steer the wheel below them (a swerve "
                       "module the file does not say is actuated)")
    group.add_argument("--castor", metavar="JOINT,...",
                       help="vertical-axis joints that swivel a castor (not actuated)")
    group.add_argument("--wheel-order", metavar="JOINT,...",
                       help="the wheels by their joints (a ball castor: its fixed joint) in the "
                       "order of u (default: the URDF's joint order)")
    group.add_argument("--base", metavar="LINK", help="the body frame's link (default: the "
                       "root link, or the link a floating/planar root joint holds)")
    group.add_argument("--name", metavar="NAME", help="the robot's name (default: the URDF's "
                       "<robot name>, made an identifier)")
    return urdf


# the URDF group's options, (flag, attribute): given for a robot that is no URDF, refused
URDF_OPTIONS = tuple((a.option_strings[0], a.dest) for a in _urdf_parser()._actions)


def parents() -> Parents:
    """Fresh parent parsers (one set per ``build_parser``)."""
    quiet = _parent()
    quiet.add_argument("-q", "--quiet", action="store_true",
                       help="no progress or summary lines on stderr")
    wheel_speed = _parent()
    wheel_speed.add_argument("--wheel-speed", choices=WHEEL_SPEEDS, default="tangential",
                             help="inputs as tangential wheel speeds r*phidot in m/s (default) "
                             "or angular speeds phidot in rad/s (check: as the files were "
                             "generated)")
    model = _parent()
    model.add_argument("--model", choices=FORWARD_MODELS, default=None,
                       help="the forward kinematics (default: the description's own rule, "
                       "robot.forward): 'paper', the ideal model (least squares if the rule is "
                       "'contact'), or 'contact', the contact model, in which a misaligned or "
                       "over-constrained robot slips (e.g. drifts sideways)")
    urdf = _urdf_parser()
    robot = argparse.ArgumentParser(add_help=False, parents=[urdf])
    robot.add_argument("robot", help=ROBOT_HELP)
    physics = _parent()
    physics.add_argument("--start", choices=STARTS, default=None,
                         help="how a physics run starts: at rest (default; as a robot spawned "
                         "in a simulator: the motors' torque limit and the wheels' slip while "
                         "it accelerates count) or moving at the reference's initial twist "
                         "(what the kinematic model assumes)")
    physics.add_argument("--swedish-contact", choices=SWEDISH_CONTACTS, default=None,
                         help="how a physics run models Swedish wheels: passive rollers (the "
                         "description's roller count) or one ideal contact per wheel with "
                         "friction along the roller axis only (default: the description's "
                         "[physics] swedish_contact, else rollers)")
    cluster = _parent()
    group = cluster.add_argument_group("where the physics runs run (dask.distributed, "
                                       "symkin[distributed])")
    group.add_argument("--workers", type=int, default=None, metavar="N",
                       help="a local cluster of N worker processes (default: the machine's "
                       "cores)")
    group.add_argument("--scheduler", metavar="ADDRESS", default=None,
                       help="run on an existing dask cluster instead, e.g. "
                       "tcp://10.0.0.5:8786 (any deployment dask supports)")
    return Parents(quiet, wheel_speed, model, urdf, robot, physics, cluster)


def import_options(args: argparse.Namespace) -> ImportOptions:
    """The URDF importer's options from the command line (one line per bad option)."""
    from symkin.description.expressions import ExpressionError, parse_expression
    from symkin.urdf import ImportOptions

    xacro_args: dict[str, str] = {}
    for item in args.xacro_arg:
        name, sep, value = item.partition(":=")
        if not sep or not name:
            raise SymkinError(f"--xacro-arg {item!r}: expected NAME:=VALUE (as xacro takes it)")
        xacro_args[name] = value
    packages: dict[str, Path] = {}
    for item in args.package_dir:
        name, sep, folder = item.partition("=")
        if not sep or not name or not folder:
            raise SymkinError(f"--package-dir {item!r}: expected PACKAGE=DIR")
        packages[name] = Path(folder)
    swedish: dict[str, str] = {}
    for item in args.swedish:
        joint, sep, angle = item.rpartition("=")
        joint = joint if sep else "*"
        try:
            parse_expression(angle, {})
        except ExpressionError as exc:
            raise SymkinError(f"--swedish {item!r}: {exc} (an angle such as -45deg or "
                              "pi/4)") from None
        if joint in swedish:
            raise SymkinError(f"--swedish {item!r}: {joint} is given twice")
        swedish[joint] = angle

    def names(text: str | None, option: str) -> tuple[str, ...] | None:
        if text is None:
            return None
        out = tuple(n.strip() for n in text.split(","))
        if not all(out):
            raise SymkinError(f"{option} {text!r}: expected NAME,NAME,... (no empty names)")
        return out

    steered = names(args.steered, "--steered") or ()
    castors = names(args.castor, "--castor") or ()
    both = set(steered) & set(castors)
    if both:
        raise SymkinError(f"--steered and --castor both name {sorted(both)[0]}")
    return ImportOptions(xacro_args=xacro_args, package_dirs=packages, swedish=swedish,
                         driven=names(args.driven, "--driven"),
                         order=names(args.wheel_order, "--wheel-order"), base=args.base,
                         name=args.name, steered=steered, castors=castors)


def load_robot_argument(args: argparse.Namespace) -> Robot:
    """``args.robot``: a preset, a description, or a URDF/xacro file imported with the
    command's import options (whose warnings go to stderr)."""
    from symkin.urdf import is_urdf

    given = [flag for flag, dest in URDF_OPTIONS if getattr(args, dest)]
    if not is_urdf(args.robot):
        if given:
            raise SymkinError(f"{given[0]} applies to a URDF or xacro robot, not "
                              f"{args.robot!r}")
        return load_robot(args.robot)
    from symkin.urdf import load_urdf

    robot, imported = load_urdf(Path(args.robot), import_options(args))
    for warning in imported.warnings:
        warn(f"{args.robot}: {warning}")
    return robot


def derive_model(args: argparse.Namespace, report: bool = False, robot: Robot | None = None
                 ) -> KinematicModel:
    """Load (unless given) and derive ``args.robot``; ``report``: print the structural class
    and the model's warnings on stderr (unless quiet)."""
    quiet = getattr(args, "quiet", True)
    robot = load_robot_argument(args) if robot is None else robot
    with Progress(quiet).step(f"deriving {robot.name}"):
        try:
            model = derivation.derive(robot, wheel_speed=getattr(args, "wheel_speed",
                                                                 "tangential"))
        except SymkinError as exc:
            if robot.imported is None:
                raise
            from symkin.urdf import in_urdf_terms, wheel_joints

            raise SymkinError(in_urdf_terms(str(exc), wheel_joints(robot))) from None
    if report and not quiet:
        print(f"  structural class: {model.structure.describe()}", file=sys.stderr)
    for warning in model.warnings():
        warn(f"{robot.name}: {warning}")
    return model
