"""Virtual wheels: wheel-shaped links with no collision shape (they touch nothing) that other
joints follow through ``<mimic>``, as in the ros2_control car demos, where one virtual front
wheel steers and one virtual rear wheel drives and the four real wheels follow them.

Such a file describes two robots: the bicycle model of its virtual wheels, and the real
wheels. The model is the one the file commands: the virtual wheels, when its ros2_control or
transmissions command a virtual wheel's joint (or say nothing, and every real wheel follows a
virtual one); the real wheels otherwise. The wheels of the other robot are left out, each
with a line that says why.
"""

from __future__ import annotations

from symkin.urdf.found import FoundWheel
from symkin.urdf.steering import mimic_line
from symkin.urdf.tree import UrdfTree

__all__ = ["split_virtual"]


def _joints(w: FoundWheel) -> set[str]:
    return {j for j in (w.joint, w.steer_joint, w.swivel_joint) if j is not None}


def split_virtual(tree: UrdfTree, wheels: list[FoundWheel], touching: set[str],
                  notes: list[str]) -> tuple[list[FoundWheel], dict[str, FoundWheel]]:
    """(the model's wheels, the virtual wheels left out by their steering joint);
    ``touching``: the names of the wheels that have a collision shape."""
    followed = {mimic_line(tree, j.name)[0] for j in tree.joints.values() if j.mimic}
    virtual = [w for w in wheels if w.name not in touching and _joints(w) & followed]
    if not virtual:
        return wheels, {}
    virtual_joints = set().union(*(_joints(v) for v in virtual))
    real = [w for w in wheels if w not in virtual]

    def leaders(w: FoundWheel) -> list[str]:
        heads = [mimic_line(tree, j)[0] for j in sorted(_joints(w))]
        return [h for h in heads if h in virtual_joints]

    followers = [w for w in real if leaders(w)]
    actuated = tree.actuated
    commanded = actuated is not None and bool(virtual_joints & actuated)
    rolling = [w for w in real if w.kind.constrains]
    if commanded or (actuated is None and rolling and all(leaders(w) for w in rolling)):
        why = ("the file commands the virtual wheels" if commanded else
               "the file says nothing about actuation and every real wheel follows one")
        for v in virtual:
            names = [w.name for w in followers if set(leaders(w)) & _joints(v)]
            notes.append(f"joint {v.name}: a virtual wheel (no collision shape; "
                         f"{', '.join(names) or 'no wheel'} follow it through mimic): a wheel "
                         f"of the model ({why})")
        for w in followers:
            notes.append(f"joint {w.name}: follows {', '.join(leaders(w))} through mimic: "
                         "the virtual wheel stands for it in the model")
        return [w for w in wheels if w in virtual or w not in followers], {}
    for v in virtual:
        notes.append(f"joint {v.name}: a virtual wheel (no collision shape, followed through "
                     "mimic) the file does not command: left out of the model, the real "
                     "wheels are")
    return real, {v.steer_joint: v for v in virtual if v.steer_joint is not None}
