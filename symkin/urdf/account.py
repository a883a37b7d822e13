"""What the importer tells the user about the file beyond the wheels it found: joint names in
ros2_control or transmissions that match no joint, wheels named for one side that sit on the
other, wheels that look Swedish imported without ``--swedish``, and, when the driven wheels
cannot determine the motion, a refusal that lists what was found and skipped, and why.

The refusal's test is the derivation's (``derivation.model``: the driven wheels' rolling rows
must tell apart the motions the fixed and steered wheels' sliding rows admit), evaluated
numerically on the found geometry, straight ahead and at a generic steering angle, so that the
message can speak of the file's joints rather than of the model's matrices.
"""

from __future__ import annotations

import difflib
import math
import re

import numpy as np

from symkin.errors import SymkinError
from symkin.urdf.found import FoundWheel
from symkin.urdf.tree import UrdfTree

__all__ = ["unmatched_names", "sides", "swedish_hint", "require_determined", "listed",
           "MAX_LISTED"]

MAX_LISTED = 8  # wheels, names or skipped joints a message lists before "and N more"
MAX_ITEM = 160  # characters of one listed item (a joint name may have thousands)
_SWEDISH_WORDS = re.compile(r"mecanum|omni|swedish|roller", re.IGNORECASE)
_SIDES = {"left": "left", "right": "right", "fl": "left", "rl": "left", "bl": "left",
          "ml": "left", "fr": "right", "rr": "right", "br": "right", "mr": "right"}


def listed(items: list[str]) -> str:
    """``items`` joined by commas, the first MAX_LISTED of them (each cut at MAX_ITEM
    characters), and how many more."""
    head = [i if len(i) <= MAX_ITEM else i[:MAX_ITEM - 3] + "..." for i in items[:MAX_LISTED]]
    more = len(items) - len(head)
    return ", ".join(head) + (f" and {more} more" if more else "")


def unmatched_names(tree: UrdfTree, warnings: list[str]) -> list[str]:
    """The ros2_control/transmission joint names that name no joint of the file (a warning
    each, with the nearest joint name)."""
    out = []
    for name in tree.controlled:
        if name in tree.joints:
            continue
        near = difflib.get_close_matches(name, list(tree.joints), n=1, cutoff=0.6)
        out.append(f"{name!r}" + (f" (did you mean {near[0]!r}?)" if near else ""))
    if out:
        warnings.append(f"ros2_control/transmission joint{'s' * (len(out) > 1)} "
                        f"{listed(out)} match{'es' * (len(out) == 1)} no joint of the file")
    return out


def sides(wheels: list[FoundWheel], warnings: list[str]) -> None:
    """A wheel whose joint is named for one side but sits on the other (a classic URDF
    mistake) stays where its geometry puts it; a warning names it."""
    for w in wheels:
        words = {_SIDES[t] for t in re.split(r"[^a-z0-9]+", w.name.lower()) if t in _SIDES}
        y = float(w.center[1])
        if len(words) != 1 or abs(y) < 1e-6:
            continue
        named = words.pop()
        actual = "left" if y > 0 else "right"
        if named != actual:
            warnings.append(f"joint {w.name}: named {named} but at y = {y:+.4g} m, on the "
                            f"{actual} of the base frame (x forward, y left): placed where its "
                            "geometry says")


def swedish_hint(tree: UrdfTree, wheels: list[FoundWheel], swedish: bool,
                 warnings: list[str]) -> None:
    """Without ``--swedish``: say when names or meshes suggest Swedish wheels, or Gazebo's
    friction or plugins do, or when fixed wheels roll in several directions (omniwheels drawn
    as plain wheels)."""
    if swedish:
        return
    rolling = [w for w in wheels if w.kind.fixed_axle and not w.kind.has_rollers]
    named, rubbing = [], []
    for w in rolling:
        link = tree.joints[w.joint].child if w.joint in tree.joints else ""
        meshes = [g.mesh for g in (*tree.links[link].collisions, *tree.links[link].visuals)] \
            if link else []
        if any(_SWEDISH_WORDS.search(text) for text in (w.name, link, *meshes)):
            named.append(w.name)
        elif link in tree.one_way_friction:
            rubbing.append(w.name)
    directions = {round(math.remainder(w.psi, math.pi), 6) for w in rolling}
    advice = ("imported as plain wheels (no --swedish): give --swedish ANGLE (the mecanum X "
              "pattern) or --swedish JOINT=ANGLE if they have rollers")
    if named:
        warnings.append(f"joint{'s' * (len(named) > 1)} {listed(named)}: names or meshes "
                        f"say mecanum or omni, {advice}")
    elif rubbing:
        warnings.append(f"joint{'s' * (len(rubbing) > 1)} {listed(rubbing)}: the file's "
                        "Gazebo friction is one-directional (a mu of 0, how Swedish wheels are "
                        f"simulated), {advice}")
    elif tree.holonomic_plugins and rolling:
        warnings.append(f"the file's Gazebo plugin {tree.holonomic_plugins[0]} moves the "
                        "body sideways, which plain fixed wheels cannot: if the wheels are "
                        "mecanum or omni, give --swedish ANGLE (the mecanum X pattern) or "
                        "--swedish JOINT=ANGLE")
    elif len(rolling) >= 3 and len(directions) >= 3:
        warnings.append(f"fixed wheels roll in {len(directions)} directions, which plain "
                        "wheels cannot do without slipping: if they are omniwheels, give "
                        "--swedish JOINT=0 for each")


def _rows(wheels: list[FoundWheel], steer: float) -> tuple[np.ndarray, np.ndarray]:
    """(sliding rows of the fixed and steered wheels, rolling rows of the driven ones) for
    the twist (vx, vy, omega), each steering input at ``steer`` (coupled wheels follow)."""
    sliding, driven = [], []
    for w in wheels:
        if not w.kind.constrains:
            continue
        angle = w.psi + w.misalignment
        if w.kind.steers:
            angle += (w.coupling[1] * steer + w.coupling[2]) if w.coupling else steer
        x, y = float(w.center[0]), float(w.center[1])
        d = np.array([math.cos(angle), math.sin(angle)])
        n = np.array([-d[1], d[0]])
        if not w.kind.has_rollers:
            sliding.append([n[0], n[1], x * n[1] - y * n[0]])
        if w.driven:
            driven.append([d[0], d[1], x * d[1] - y * d[0]])
    return np.array(sliding).reshape(-1, 3), np.array(driven).reshape(-1, 3)


def _undetermined(wheels: list[FoundWheel], steer: float) -> int | None:
    """How many admissible motions the driven wheels fail to tell apart (None: the sliding
    rows admit none at this angle, so this angle says nothing)."""
    sliding, driven = _rows(wheels, steer)
    if sliding.size:
        _, s, vt = np.linalg.svd(sliding)
        rank = int(np.sum(s > 1e-9 * max(1.0, s.max())))
        basis = vt[rank:].T
    else:
        basis = np.eye(3)
    if basis.shape[1] == 0:
        return None
    seen = np.linalg.matrix_rank(driven @ basis, tol=1e-9) if driven.size else 0
    return basis.shape[1] - seen


def _wheel_line(w: FoundWheel) -> str:
    where = f"y {float(w.center[1]):+.3g} m"
    return f"{w.name} ({w.type.value}, {where}, {w.why or 'not driven'})"


def require_determined(wheels: list[FoundWheel], unmatched: list[str], skipped: list[str]
                       ) -> None:
    """Refuse a robot with no driven wheel, or whose driven wheels cannot determine its
    motion (straight ahead and at a generic steering angle), with one line that lists the
    wheels found (kind, side, driven or why not), the ros2_control names that match no
    joint, and the wheel-like joints skipped with their reasons."""
    if any(w.kind.has_rollers for w in wheels):
        problem = None if any(w.driven for w in wheels) else "no wheel is driven"
    elif not any(w.driven for w in wheels):
        problem = "no wheel is driven"
    else:
        straight = _undetermined(wheels, 0.0)
        turned = _undetermined(wheels, 0.3) if any(w.kind.steers for w in wheels) else straight
        problem = None if not straight or not turned else (
            f"the driven wheels do not determine the motion ({straight} of the motions the "
            "other wheels allow is not seen by any driven wheel's speed)")
    if problem is None:
        return
    parts = [problem, "wheels found: " + listed([_wheel_line(w) for w in wheels])]
    if unmatched:
        parts.append("ros2_control/transmission joints matching no joint: " +
                     listed(unmatched))
    if skipped:
        parts.append("skipped: " + listed(skipped))
    if any(w.joint is not None for w in wheels):
        parts.append("give --driven JOINT,... to choose the driven wheels")
    else:
        parts.append("no wheel found has a spin joint that could be driven")
    raise SymkinError("; ".join(parts))
