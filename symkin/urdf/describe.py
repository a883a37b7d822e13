"""Write the classified wheels as a symkin description (TOML text) with named parameters.

Geometry becomes parameters where the wheels share it, so the derived model reads like the
presets: one radius ``wheel_radius`` (per axle if they differ), the ``track`` (2|y|) of wheels
symmetric about the x axis, the ``wheelbase`` (front to rear axle) of axles symmetric about the
y axis, or the distances ``front_axle``/``rear_axle`` from the origin. Coordinates are grouped
when they agree to ``SAME`` (relative); values are written with 12 significant digits.
Every decision of the importer is a comment above the table it shaped.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from symkin.description.loader import JOINT_NAME
from symkin.description.names import MAX_LENGTH, check_identifier
from symkin.urdf.classify import Classified, FoundWheel
from symkin.urdf.tree import STEP, UrdfTree

__all__ = ["describe", "robot_name"]

SAME = 1e-9


@dataclass
class _Parameter:
    name: str
    value: float
    latex: str | None
    description: str


def _number(value: float) -> str:
    text = f"{round(value, 12):.12g}"  # 1e-12 m: what is left of composing exact rotations
    return "0" if text in ("0", "-0") else text


def _pi_text(f: Fraction) -> str:
    f = Fraction(math.remainder(float(f), 2.0)).limit_denominator(24)  # in (-1, 1]
    if f == -1:
        f = Fraction(1)
    if f == 0:
        return "0"
    sign = "-" if f < 0 else ""
    p, q = abs(f.numerator), f.denominator
    head = "pi" if p == 1 else f"{p}*pi"
    return f"{sign}{head}" + (f"/{q}" if q != 1 else "")


def _same(a: float, b: float) -> bool:
    return abs(a - b) <= SAME * max(1.0, abs(a), abs(b))


def _groups(values: list[float]) -> list[tuple[float, list[int]]]:
    """|value| groups in order of first appearance: (magnitude, indices); zero is its own."""
    out: list[tuple[float, list[int]]] = []
    for i, v in enumerate(values):
        for magnitude, members in out:
            if _same(abs(v), magnitude):
                members.append(i)
                break
        else:
            out.append((abs(v), [i]))
    return out


def _unique(name: str, taken: set[str]) -> str:
    """``name``, or ``name_2``, ``name_3``, ... (shortened to fit MAX_LENGTH) if taken."""
    out, n = name, 2
    while out in taken:
        suffix = f"_{n}"
        out, n = f"{name[:MAX_LENGTH - len(suffix)].rstrip('_')}{suffix}", n + 1
    taken.add(out)
    return out


def _place(xs: list[float], indices: list[int]) -> str:
    """Where a group of wheels is along x: front, rear, middle or mixed."""
    signs = {(1 if xs[i] > SAME else -1 if xs[i] < -SAME else 0) for i in indices}
    return {frozenset({1}): "front", frozenset({-1}): "rear",
            frozenset({0}): "middle"}.get(frozenset(signs), "")


_X_NAMES = {  # kind of axle group -> (parameter, LaTeX, description)
    "wheelbase": ("wheelbase", "W", "wheelbase (from the axle at the origin to the other axle)"),
    "both": ("axle_offset", "d", "distance from the origin to the axles ahead of and behind it"),
    "front": ("front_axle", "l_{f}", "distance from the origin forward to the front axle"),
    "rear": ("rear_axle", "l_{r}", "distance from the origin back to the rear axle"),
}


def _x_parameters(xs: list[float], taken: set[str]) -> tuple[list[_Parameter], list[str]]:
    """Axles (groups of equal |x|): one pair symmetric about the y axis is the wheelbase
    (x = +-wheelbase/2); one axle and wheels at x = 0 is the wheelbase from the origin;
    otherwise each axle is its distance from the origin, front or rear."""
    groups = [(m, idx) for m, idx in _groups(xs) if m > SAME]
    exprs = ["0"] * len(xs)
    params: list[_Parameter] = []
    has_zero = len(groups) < len(_groups(xs))
    for magnitude, members in groups:
        signs = {xs[i] > 0 for i in members}
        if len(groups) == 1 and len(signs) == 2:
            name = _unique("wheelbase", taken)
            params.append(_Parameter(name, 2 * magnitude, "W" if name == "wheelbase" else None,
                                     "wheelbase (front axle to rear axle)"))
            for i in members:
                exprs[i] = f"{name}/2" if xs[i] > 0 else f"-{name}/2"
            continue
        kind = ("wheelbase" if len(groups) == 1 and has_zero else "both" if len(signs) == 2
                else "front" if True in signs else "rear")
        base, latex, what = _X_NAMES[kind]
        name = _unique(base, taken)
        params.append(_Parameter(name, magnitude, latex if name == base else None, what))
        for i in members:
            exprs[i] = name if xs[i] > 0 else f"-{name}"
    return params, exprs


def _y_parameters(ys: list[float], xs: list[float], taken: set[str]
                  ) -> tuple[list[_Parameter], list[str]]:
    groups = [(m, idx) for m, idx in _groups(ys) if m > SAME]
    exprs = ["0"] * len(ys)
    params: list[_Parameter] = []
    for magnitude, members in groups:
        place = _place(xs, members) if len(groups) > 1 else ""
        both = len({ys[i] > 0 for i in members}) == 2
        if both:
            base = f"{place}_track" if place else "track"
            latex = {"track": "T", "front_track": "T_{f}", "rear_track": "T_{r}",
                     "middle_track": "T_{m}"}.get(base)
            name = _unique(base, taken)
            params.append(_Parameter(name, 2 * magnitude, latex if name == base else None,
                                     f"track ({place + ' ' if place else ''}left to right "
                                     "contact points)"))
            for i in members:
                exprs[i] = f"{name}/2" if ys[i] > 0 else f"-{name}/2"
        else:
            name = _unique(f"{place}_lateral_offset" if place else "lateral_offset", taken)
            params.append(_Parameter(name, magnitude, None, "distance of the wheel from the "
                                     "x axis, sideways"))
            for i in members:
                exprs[i] = name if ys[i] > 0 else f"-{name}"
    return params, exprs


def _radius_parameters(radii: list[float], xs: list[float], taken: set[str]
                       ) -> tuple[list[_Parameter], list[str]]:
    groups = _groups(radii)
    exprs = [""] * len(radii)
    params: list[_Parameter] = []
    for magnitude, members in groups:
        place = _place(xs, members) if len(groups) > 1 else ""
        base = f"{place}_wheel_radius" if place else "wheel_radius"
        name = _unique(base, taken)
        latex = {"wheel_radius": "r", "front_wheel_radius": "r_{f}",
                 "rear_wheel_radius": "r_{r}", "middle_wheel_radius": "r_{m}"}.get(name)
        params.append(_Parameter(name, magnitude, latex, f"{place + ' ' if place else ''}"
                                 "wheel radius"))
        for i in members:
            exprs[i] = name
    return params, exprs


def _beta(x: float, y: float, xe: str, ye: str, psi: float) -> str:
    """The description's beta for a wheel at (x, y) rolling along psi: beta = psi + pi/2 -
    alpha (docs/guide/conventions.md, "A wheel's position and angles"), alpha = atan2(y, x)
    written out when it is not exact."""
    turn = Fraction(round(psi / STEP), 12)
    if xe == "0" and ye == "0":
        return _pi_text(turn + Fraction(1, 2))
    if xe == "0":
        return _pi_text(turn + (0 if y > 0 else 1))
    if ye == "0":
        return _pi_text(turn + (Fraction(1, 2) if x > 0 else Fraction(-1, 2)))
    head = _pi_text(turn + Fraction(1, 2))
    return f"{'' if head == '0' else head + ' '}- atan2({ye}, {xe})"


_POSITION_WORDS = {"front": "f", "rear": "r", "back": "r", "middle": "m", "mid": "m",
                   "center": "m", "centre": "m", "left": "l", "right": "r"}


_SHORT_POSITIONS = {"fl": "fl", "fr": "fr", "rl": "rl", "rr": "rr", "bl": "rl", "br": "rr",
                    "ml": "ml", "mr": "mr"}


def _labels(names: list[str], castor: list[bool]) -> list[str]:
    """Short LaTeX subscripts from position words (fl, fr, rl, rr; L, R), else 1, 2, ...;
    castors c, c2, ..."""
    rolling = _rolling_labels([n for n, c in zip(names, castor) if not c])
    castors = iter(["c"] + [f"c{i}" for i in range(2, len(names) + 2)])
    return [next(castors) if c else rolling.pop(0) for c in castor]


def _rolling_labels(names: list[str]) -> list[str]:
    labels = []
    for name in names:
        tokens = re.split(r"[_\W]+", name.lower())
        short = [_SHORT_POSITIONS[t] for t in tokens if t in _SHORT_POSITIONS]
        if short:  # fl_wheel, rr_wheel
            labels.append(short[0])
            continue
        along = [_POSITION_WORDS[t] for t in tokens if t in ("front", "rear", "back", "middle",
                                                            "mid", "center", "centre")]
        side = [_POSITION_WORDS[t] for t in tokens if t in ("left", "right")]
        labels.append("".join(along[:1] + side[:1]))
    if all(len(label) == 1 and label in "lr" for label in labels):
        labels = [label.upper() for label in labels]
    if "" in labels or len(set(labels)) != len(labels):
        labels = [str(i + 1) for i in range(len(names))]
    return labels


def _identifier(text: str, fallback: str) -> str:
    name = re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_").lower()
    name = re.sub(r"_+", "_", name)
    if not name or not name[0].isalpha():
        name = f"{fallback}_{name}".rstrip("_")
    return name[:40].rstrip("_")


def robot_name(tree: UrdfTree, stem: str) -> str:
    """The URDF's robot name as an identifier (the file's stem if it has none)."""
    return _identifier(tree.name or stem, "robot")


def _wheel_names(wheels: list[FoundWheel], taken: set[str]) -> list[str]:
    """Identifiers from the wheels' joint names, unique among themselves and the parameters
    (and what symkin names after them: steer_<wheel>, the steering input ``steer``)."""
    taken = set(taken) | {"steer", "lateral_weight"}
    out = []
    for w in wheels:
        name = _identifier(re.sub(r"(_?(joint|link))$", "", w.name, flags=re.IGNORECASE)
                           or w.name, "wheel")
        if check_identifier(name) is not None:
            name = _identifier(f"wheel_{name}", "wheel")
        out.append(_unique(name, taken))
    return out


def _comment(text: str) -> str:
    """Text for a TOML comment line: names as written in any script; what would end or
    break the line (control characters) becomes ``?``; at most 2000 characters."""
    text = "".join(c if c.isprintable() else "?" for c in text)
    return text if len(text) <= 2000 else text[:1997] + "..."


def _joint_problem(name: str) -> str:
    """Why a joint name is left out of ``joint =`` (ROS 2 parameter values take these)."""
    if len(name) > 100:
        return f"{len(name)} characters, longer than the 100 a joint = field takes"
    return "not a name ROS 2 parameters take (letters, digits, _ . / : -)"


def _plain(text: str) -> str:
    """A one-line plain text field (the loader's rules) from URDF names."""
    return re.sub(r"[^A-Za-z0-9 ._:;/()+,='-]", "_", text)[:300]


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    """The z component of a x b for plane vectors."""
    return float(a[0] * b[1] - a[1] * b[0])


def _overconstrained(wheels: list[FoundWheel]) -> bool:
    """Fixed standard wheels on more than one axle line: no rotation satisfies them all. The
    nominal lines: a misaligned axle is the misalignment model's (delta), as in the presets."""
    lines: list[tuple[np.ndarray, np.ndarray]] = []
    for w in wheels:
        if not w.kind.fixed_axle:
            continue
        direction = np.array([math.cos(w.psi), math.sin(w.psi)])
        axle = np.array([-direction[1], direction[0]])
        point = w.center[:2]
        if not any(abs(_cross(axle, a)) < 1e-9 and abs(_cross(a, point - p)) < 1e-9
                   for p, a in lines):
            lines.append((point, axle))
    return len(lines) > 1


def _ackermann(wheels: list[FoundWheel], xe: list[str], ye: list[str]) -> dict | None:
    """Two steered wheels on one axle, symmetric about x, with one axle of fixed wheels
    behind or ahead: the car a steering controller commands with exact Ackermann geometry."""
    steered = [i for i, w in enumerate(wheels) if w.kind.steers]
    fixed = [i for i, w in enumerate(wheels) if w.kind.fixed_axle]
    if len(steered) != 2 or not fixed:
        return None
    a, b = (wheels[i] for i in steered)
    if not (_same(a.center[0], b.center[0]) and _same(a.center[1], -b.center[1])
            and abs(a.center[1]) > SAME and a.coupling is None and b.coupling is None
            and abs(math.sin(a.psi)) < 1e-12 and abs(math.sin(b.psi)) < 1e-12
            and not a.misalignment and not b.misalignment):
        return None
    rear_x = {wheels[i].center[0] for i in fixed}
    if not all(_same(x, next(iter(rear_x))) for x in rear_x):
        return None
    if not a.center[0] > next(iter(rear_x)) + SAME:  # steered axle ahead of the fixed one
        return None
    return {"steered": steered, "front": xe[steered[0]], "rear": xe[fixed[0]],
            "track": ye[steered[0]] if a.center[1] > 0 else ye[steered[1]]}


def _wheelbase_text(front: str, rear: str) -> str:
    name = front.removesuffix("/2")
    if front.endswith("/2") and rear == f"-{name}/2":  # axles at +-wheelbase/2
        return name
    if rear == "0":
        return front
    if rear.startswith("-"):
        return f"({front} + {rear[1:]})"
    return f"({front} - {rear})"


def _line(name: str, multiplier: float, offset: float) -> str:
    """``multiplier * name + offset`` in the description grammar, the ones left out."""
    text = name if multiplier == 1 else f"-{name}" if multiplier == -1 else \
        f"{_number(multiplier)}*{name}"
    if offset:
        text += f" + {_number(offset)}" if offset > 0 else f" - {_number(-offset)}"
    return text


def _coupled_inputs(classified: Classified, wheels: list[FoundWheel], names: list[str],
                    rolling: list[int], x_exprs: list[str], y_exprs: list[str],
                    taken: set[str]) -> dict[str, dict]:
    """The declared steering inputs that mimic-coupled wheels follow, by leading joint: the
    input's name, position (the leading wheel's expressions, or numbers for a virtual
    wheel), limit and joint."""
    out = {}
    index = {w.name: k for k, w in enumerate(wheels)}
    for spec in classified.inputs:
        if spec.wheel is not None and spec.wheel in index:
            k = index[spec.wheel]
            name = f"steer_{names[k]}"
            j = rolling.index(k)
            x, y = x_exprs[j], y_exprs[j]
        else:
            name = _unique(_identifier("steer_" + re.sub(r"(_?joint)$", "", spec.joint),
                                       "steer"), taken)
            x, y = _number(float(spec.center[0])), _number(float(spec.center[1]))
        taken.add(name)
        out[spec.joint] = {"name": name, "x": x, "y": y, "limit": spec.limit,
                           "joint": spec.joint}
    return out


def describe(tree: UrdfTree, classified: Classified, *, name: str, source: str,
             command: str) -> str:
    """The description TOML of the imported robot; ``command``: how it was imported (for
    the comment at the top)."""
    wheels = classified.wheels
    rolling = [i for i, w in enumerate(wheels) if w.kind.constrains]
    xs = [float(wheels[i].center[0]) for i in rolling]
    ys = [float(wheels[i].center[1]) for i in rolling]
    taken: set[str] = set()
    radius_params, radius_exprs = _radius_parameters([wheels[i].radius for i in rolling], xs,
                                                     taken)
    x_params, x_exprs = _x_parameters(xs, taken)
    y_params, y_exprs = _y_parameters(ys, xs, taken)
    params = radius_params + y_params + x_params
    rolling_wheels = [wheels[i] for i in rolling]
    car = _ackermann(rolling_wheels, x_exprs, y_exprs)
    contact = _overconstrained(wheels)
    mimicked = any(w.coupling is not None for w in wheels)  # a mimic's line, not Ackermann's
    names = _wheel_names(wheels, taken)
    labels = _labels(names, [not w.kind.constrains for w in wheels])

    lines = [f"# Imported from {_comment(source)} by: {_comment(command)}",
             "# Every decision of the importer (edit this file to change them):"]
    lines += [f"#   {_comment(n)}" for n in classified.notes]
    unnamed = sorted({j for w in wheels for j in (w.joint, w.steer_joint)
                      if j is not None and not JOINT_NAME.fullmatch(j)})
    lines += [f"#   joint {_comment(repr(j))}: {_joint_problem(j)}, left out of joint ="
              for j in unnamed]
    if car:
        lines.append("#   the two steered wheels turn through one input by exact Ackermann "
                     "geometry (as ackermann_steering_controller commands them)")
    if contact:
        lines.append("#   fixed wheels on more than one axle: the robot turns by slipping, "
                     "forward = 'contact'")
    elif mimicked:
        lines.append("#   steering coupled through mimic (its multiplier and offset, not exact "
                     "Ackermann geometry): the wheels slip when they turn, forward = 'contact'")
    contact = contact or mimicked
    lines += [f"# warning: {_comment(w)}" for w in classified.warnings]
    lines += ["[robot]", f"name = {json.dumps(name)}",
              f"title = {json.dumps(_plain(f'{tree.name or name} (imported from URDF)'))}",
              f"summary = {json.dumps(_plain(f'{len(rolling)} wheels imported from {source}'))}"]
    if contact:
        lines.append('forward = "contact"')
    if JOINT_NAME.fullmatch(classified.base):
        lines.append(f"base_frame = {json.dumps(classified.base)}   # the URDF link of the "
                     "origin")
    for p in params:
        lines += ["", f"[parameters.{p.name}]", f"value = {_number(p.value)}", 'unit = "m"']
        if p.latex:
            lines.append(f"latex = {json.dumps(p.latex)}")
        lines.append(f"description = {json.dumps(p.description)}")

    masses = [link.mass for link in tree.links.values() if link.mass]
    if masses:
        lines += ["", "# Physics simulation (symkin.physics): the URDF's masses; every other "
                  "setting at its documented default", "[physics]",
                  f"mass = {_number(sum(masses))}   # kg, every link's inertial mass"]
    steer_input = None
    if car:
        front, rear, track = car["front"], car["rear"], car["track"]
        a = rolling_wheels[car["steered"][0]]
        b = rolling_wheels[car["steered"][1]]
        rear_wheel = next(w for w in rolling_wheels if w.kind.fixed_axle)
        wb = float(a.center[0] - rear_wheel.center[0])
        half = abs(float(a.center[1]))
        steer_input = {"wb": _wheelbase_text(front, rear), "track": track.split("/")[0]}
        limited = a.steer_limit is not None and b.steer_limit is not None
        lines += ["", "# the virtual front wheel of the bicycle model: its angle is the "
                  "steering input" + ("; its limit is where the inner wheel reaches its joint "
                                      "limit" if limited else
                                      " (the steering joints have no limits)"),
                  "[steering.steer]", f"x = {json.dumps(front)}", "y = 0"]
        if limited:
            inner = min(a.steer_limit, b.steer_limit)
            # the bicycle angle at which the inner wheel reaches its joint limit: tan(inner) =
            # W tan(sigma) / (W - (T/2) tan(sigma))
            limit = math.atan2(wb * math.sin(inner),
                               wb * math.cos(inner) + half * math.sin(inner))
            lines.append(f"limit = {math.floor(limit * 1e9) / 1e9!r}")
        lines += ['latex = "\\\\sigma"',
                  'description = "bicycle steering angle at the centre of the front axle"']
    coupled = _coupled_inputs(classified, wheels, names, rolling, x_exprs, y_exprs, taken)
    for spec in coupled.values():
        lines += ["", f"# steering input {spec['name']}: the angle of joint "
                  f"{_comment(spec['joint'])}, which other wheels follow through mimic",
                  f"[steering.{spec['name']}]", f"x = {json.dumps(spec['x'])}",
                  f"y = {json.dumps(spec['y'])}"]
        if spec["limit"] is not None:
            lines.append(f"limit = {math.floor(spec['limit'] * 1e9) / 1e9!r}")
        lines.append(f"description = {json.dumps(_plain('angle of joint ' + spec['joint']))}")

    for k, (w, wname, label) in enumerate(zip(wheels, names, labels)):
        lines.append("")
        lines.append("[[wheels]]")
        lines += [f"name = {json.dumps(wname)}", f"label = {json.dumps(label)}",
                  f"type = {json.dumps(w.type.value)}"]
        if not w.kind.constrains:  # no parameters: its place and offset as numbers
            x, y = float(w.center[0]), float(w.center[1])
            lines += [f"x = {_number(x)}", f"y = {_number(y)}", "beta = 0",
                      f"radius = {_number(w.radius)}", f"offset = {_number(w.castor_offset)}",
                      "driven = false"]
        else:
            j = rolling.index(k)
            xe, ye = x_exprs[j], y_exprs[j]
            lines += [f"x = {json.dumps(xe)}", f"y = {json.dumps(ye)}",
                      f"beta = {json.dumps(_beta(xs[j], ys[j], xe, ye, w.psi))}",
                      f"radius = {json.dumps(radius_exprs[j])}"]
            if w.gamma is not None:
                lines.append(f"gamma = {json.dumps(w.gamma)}")
            lines.append(f"driven = {'true' if w.driven else 'false'}")
            if w.misalignment:
                lines.append(f"delta = {_number(w.misalignment)}   # "
                             f"{math.degrees(w.misalignment):.4g} deg, from the URDF's origin")
            if w.kind.steers and car is not None:
                sign = "-" if w.center[1] > 0 else "+"
                wb, tr = steer_input["wb"], steer_input["track"]
                lines.append(f'steer_angle = "atan2({wb}*sin(steer), {wb}*cos(steer) {sign} '
                             f'{tr}/2*sin(steer))"')
            elif w.kind.steers and w.coupling is not None:
                head, multiplier, offset = w.coupling
                text = _line(coupled[head]["name"], multiplier, offset)
                lines.append(f"steer_angle = {json.dumps(text)}   # mimic")
            elif w.kind.steers:
                lines.append(f"steer_input = {json.dumps('steer_' + wname)}")
                if w.steer_limit is not None:
                    lines.append(f"steer_limit = {math.floor(w.steer_limit * 1e9) / 1e9!r}")
        if w.joint is not None and w.joint not in unnamed:
            lines.append(f"joint = {json.dumps(w.joint)}")
            if w.joint in tree.reductions:
                reduction, actuator = tree.reductions[w.joint]
                lines.append(f"transmission_reduction = {_number(reduction)}   # actuator "
                             f"{_comment(actuator) or '(unnamed)'} turns per wheel turn")
            if w.spin_velocity is not None and w.kind.constrains:
                lines.append(f"spin_rate_limit = {_number(w.spin_velocity)}   # rad/s, the "
                             "joint's velocity limit")
        if w.steer_joint is not None and w.steer_joint not in unnamed:
            lines.append(f"steer_joint = {json.dumps(w.steer_joint)}")
            if w.steer_sign < 0:
                lines.append("steer_joint_reversed = true   # it turns about -z")
            if w.steer_velocity is not None:
                lines.append(f"steer_rate_limit = {_number(w.steer_velocity)}   # rad/s, the "
                             "steering joint's velocity limit")
    return "\n".join(lines) + "\n"
