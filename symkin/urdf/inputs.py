"""Which wheels are driven, their roller angles, and their order in u.

* **driven**: the wheels whose spin joints the file actuates (ros2_control command interface
  or transmission), or that follow an actuated joint through ``<mimic>``; every wheel if the
  file says nothing about actuation; ``--driven`` chooses.
* **rollers** (``--swedish``): a joint's roller angle, or ``*`` for the mecanum X pattern.
* **order**: the URDF's joint order, or ``--wheel-order``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from symkin.errors import SymkinError
from symkin.urdf.account import listed
from symkin.urdf.found import FoundWheel
from symkin.urdf.steering import actuated_through_mimic, mimic_line
from symkin.urdf.tree import UrdfTree
from symkin.wheels import WheelType

__all__ = ["drive", "rollers", "order", "negated"]


def drive(tree: UrdfTree, wheels: list[FoundWheel], driven: Sequence[str] | None,
          notes: list[str]) -> None:
    """Mark the driven wheels (each with the reason, ``FoundWheel.why``)."""
    joints = {w.joint for w in wheels if w.joint is not None}
    if driven is not None:
        for name in driven:
            if name not in joints:
                spinless = [w.name for w in wheels if w.joint is None and w.steer_joint]
                known = listed(sorted(joints)) or "none" + (
                    f"; {listed(spinless)} steer wheels that no joint spins" if spinless else "")
                raise SymkinError(f"--driven {name}: not a wheel joint (wheel spin joints: "
                                  f"{known})")
        chosen = set(driven)
        how = "--driven"
    elif tree.actuated is not None:
        chosen = joints & actuated_through_mimic(tree)
        how = "the file's ros2_control/transmission joints"
    else:
        chosen = joints
        how = "the file says nothing about actuation: every wheel"
    for w in wheels:
        w.driven = w.joint in chosen and w.kind.not_driven is None
        if w.why and not w.driven:
            continue
        if w.joint is None:
            w.why = "no spin joint"
        elif w.driven and driven is None and tree.actuated is not None \
                and w.joint not in tree.actuated:
            w.why = f"driven: follows {mimic_line(tree, w.joint)[0]} through mimic"
        elif w.driven:
            w.why = {"--driven": "driven: --driven",
                     "the file's ros2_control/transmission joints":
                         "driven: in ros2_control/transmission"}.get(how, "driven: every wheel")
        elif w.kind.not_driven is not None:
            w.why = f"not driven: {w.kind.not_driven}"
        else:
            w.why = ("not driven: not in --driven" if driven is not None else
                     "not driven: no command interface or transmission")
    names = [w.joint for w in wheels if w.driven]
    notes.append(f"driven: {', '.join(names) or 'none'} ({how})")


def negated(text: str) -> str:
    """``-text`` in the description grammar (``-45deg`` -> ``45deg``)."""
    if text.startswith("-") and not any(c in text[1:] for c in "+-"):
        return text[1:]
    return f"-{text}" if not any(c in text for c in "+-") else f"-({text})"


def rollers(wheels: list[FoundWheel], swedish: Mapping[str, str], notes: list[str]) -> None:
    """Make the wheels ``swedish`` names Swedish, with their roller angles."""
    if not swedish:
        return
    by_joint = {w.joint: w for w in wheels if w.joint is not None}
    pattern = swedish.get("*")
    for name in swedish:
        if name != "*" and name not in by_joint:
            raise SymkinError(f"--swedish {name}: not a wheel joint (wheel joints: "
                              f"{listed(sorted(by_joint))})")
    for w in wheels:
        text = swedish.get(w.joint or "", None)
        if text is None and pattern is not None and w.kind.constrains:
            x, y = float(w.center[0]), float(w.center[1])
            if abs(x) < 1e-9 or abs(y) < 1e-9:
                raise SymkinError(f"--swedish {pattern}: wheel {w.joint} is on an axis of the "
                                  "base frame, so the mecanum X pattern gives it no roller "
                                  f"direction: give --swedish {w.joint}=ANGLE")
            # the X pattern: front-left and rear-right rollers at -angle, the others +angle
            text = negated(pattern) if x * y > 0 else pattern
        if text is None:
            continue
        if not w.kind.fixed_axle:
            raise SymkinError(f"--swedish {w.joint or w.name}: the wheel is {w.type}; only "
                              "wheels fixed to the chassis can be Swedish in this framework")
        w.type, w.gamma = WheelType.SWEDISH, text
        notes.append(f"joint {w.joint}: Swedish wheel, roller angle gamma = {text} (--swedish)")


def order(wheels: list[FoundWheel], given: Sequence[str] | None, notes: list[str]
          ) -> list[FoundWheel]:
    """The wheels in the order of u: ``given`` (--wheel-order) first, then the URDF's."""
    by_index = sorted(wheels, key=lambda w: w.index)
    if given is None:
        notes.append("wheel order: the URDF's joint order")
        return by_index
    names = {w.name: w for w in wheels}
    unknown = [n for n in given if n not in names]
    if unknown:
        raise SymkinError(f"--wheel-order {unknown[0]}: not a wheel (wheels: "
                          f"{listed(list(names))})")
    if len(set(given)) != len(given):
        raise SymkinError("--wheel-order names a wheel twice")
    rest = [w for w in by_index if w.name not in given]
    notes.append("wheel order: " + ", ".join(given) + (" (--wheel-order), then the others in "
                                                       "the URDF's order" if rest else
                                                       " (--wheel-order)"))
    return [names[n] for n in given] + rest
