"""Jinja2 environment and the facts every generated file's preamble states."""

from __future__ import annotations

import hashlib
import re
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import jinja2

from symkin.derivation.model import KinematicModel

__all__ = ["template_root", "environment", "render_template", "provenance", "Provenance",
           "read_provenance", "PREAMBLE"]


def template_root() -> Path:
    """``symkin/templates`` inside an installed wheel, ``templates/`` in a source checkout."""
    # the package's folder (what importlib.resources.files would return, without importing
    # it: 25 ms of a cold start)
    packaged = Path(__file__).parents[1] / "templates"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[2] / "templates"


@cache
def environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(template_root())),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
        # constant folding at compile time: each template is rendered once or twice per
        # process, so folding costs more (some 7 ms of a cold start) than it saves
        optimized=False,
        auto_reload=False,  # nor re-read a template whose file changed since it was loaded
    )


def render_template(target: str, template: str, robot_name: str,
                    filters: dict[str, Callable[[str], str]] | None = None, **context: object
                    ) -> tuple[str, str]:
    """Render ``templates/<target>/<template>``; returns (file name, text).

    The template's file name carries the placeholder ROBOT and the suffix .jinja.
    ``filters``: the target's Jinja filters (its comment escaping, ``c_comment``), named after
    the target since the environment is shared; registered before the template is compiled.
    """
    name = f"{target}/{template}"
    env = environment()
    env.filters.update(filters or {})
    text = env.get_template(name).render(template_name=name, **context)
    return template.replace("ROBOT", robot_name).removesuffix(".jinja"), text


def provenance(model: KinematicModel) -> dict[str, str]:
    """What generated a file from what: version, description source and its digest, the
    wheel-speed convention, and the preamble's line on calibrated values ("" if none)."""
    from symkin import __version__
    from symkin.description.loader import preset_path
    from symkin.printing.spec import calibration_preamble

    robot = model.robot
    if robot.source.startswith("preset "):
        raw = preset_path(robot.name).read_bytes()
        source = robot.source
    else:
        # imported from a URDF: the description it became (options such as --xacro-arg
        # change it, the URDF's bytes stay the same)
        raw = robot.imported.encode() if robot.imported is not None else \
            Path(robot.source).read_bytes()
        # the file name only (output must not depend on how the path was typed), made safe
        # for comments and docstrings
        source = re.sub(r"[^A-Za-z0-9._ -]", "_", Path(robot.source).name)
        if robot.imported is not None:
            source += ", imported"
    return {
        "version": __version__,
        "source": source,
        "digest": hashlib.sha256(raw).hexdigest()[:16],
        "wheel_speed": model.wheel_speed,
        "calibration": calibration_preamble(robot),
    }


# The preamble's provenance, as every target writes it in its first comment (the comment's
# markers and line breaks aside): "... from SOURCE (sha256 DIGEST) ..." with DIGEST 16
# lowercase hex digits, the first such parenthesis of the file's first PREAMBLE characters;
# and, where the file states it, "Wheel speeds are CONVENTION" (tangential or angular).
PREAMBLE = 4000
_DIGEST = re.compile(r"\(sha256 ([0-9a-f]{16})\)")
_WHEEL_SPEED = re.compile(r"Wheel speeds are (tangential|angular)\b")


@dataclass(frozen=True)
class Provenance:
    """What a generated file's preamble says it was generated from: the description's
    ``digest`` (``provenance(model)["digest"]``) and the ``wheel_speed`` convention (None
    where the file does not say: the documents of a robot without it, MJCF, ROS 2)."""

    digest: str
    wheel_speed: str | None


def read_provenance(text: str) -> Provenance | None:
    """The provenance of a generated file's ``text`` (its preamble is enough), None if it has
    none (not a file symkin generated)."""
    head = text[:PREAMBLE]
    digest = _DIGEST.search(head)
    if digest is None:
        return None
    speed = _WHEEL_SPEED.search(head)
    return Provenance(digest.group(1), speed.group(1) if speed else None)
