"""Read a URDF or xacro file as untrusted input and return the URDF XML text.

* Size: at most ``MAX_BYTES`` per file (input and xacro output alike).
* XML: every file is parsed by ``defusedxml`` first, which refuses entity declarations and
  external entities (billion laughs, XXE) before anything else reads it; element nesting is
  bounded by ``MAX_DEPTH``.
* xacro: a file is xacro when it declares the xacro namespace or uses ``${...}``/``$(...)``
  (many ``.urdf`` files in the wild still do). It is expanded by the ``xacro`` package in a
  child process (``symkin.urdf.xacro_child``) with CPU, memory and wall-time limits, because
  xacro evaluates ``${...}`` as (restricted) Python: a macro that recurses forever or an
  expression such as ``${'x' * 10**10}`` must stop with a message, not hang this process.
  ``$(find PKG)`` resolves through the user's ``--package-dir PKG=DIR`` map (there is no ROS
  installation to ask), ``$(arg NAME)`` through ``--xacro-arg NAME:=VALUE`` and the file's own
  ``<xacro:arg>`` defaults. Every file xacro includes is checked like the input.
"""

from __future__ import annotations

import codecs
import json
import os
import re
import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path

from symkin.errors import SymkinError
from symkin.urdf.xml_check import MAX_DEPTH

__all__ = ["read_urdf", "check_xml", "MAX_BYTES", "MAX_DEPTH", "XACRO_SECONDS"]

MAX_BYTES = 8 * 1024 * 1024  # the largest robot descriptions in public packages are ~1 MB
XACRO_SECONDS = 30.0  # wall time for the expansion, the child's CPU limit is the same
XACRO_MEMORY = 2 * 1024**3  # bytes of address space for the child

_XACRO_MARKUP = re.compile(rb"xmlns:xacro|<xacro:|\$\{|\$\(")


def check_xml(data: bytes, source: str) -> None:
    """``xml_check.check_xml`` with the file's name in the one-line error."""
    from symkin.urdf.xml_check import XmlRefused
    from symkin.urdf.xml_check import check_xml as check

    try:
        check(data)
    except XmlRefused as exc:
        raise SymkinError(f"{source}: {exc}") from None


def _read(path: Path, source: str) -> bytes:
    if path.is_dir():
        raise SymkinError(f"{source}: is a folder, not a URDF or xacro file")
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise SymkinError(f"{source}: {size:,} bytes is larger than a robot description "
                              f"(at most {MAX_BYTES:,})")
        with path.open("rb") as f:
            data = f.read(MAX_BYTES + 1)
    except OSError as exc:
        raise SymkinError(f"{source}: cannot read: {exc.strerror or exc}") from None
    if len(data) > MAX_BYTES:  # grew while read
        raise SymkinError(f"{source}: larger than {MAX_BYTES:,} bytes")
    return data


def _text(data: bytes) -> str:
    """The file's text: UTF-16 or UTF-32 by their byte-order marks (and UTF-8's), else
    UTF-8; the XML declaration, whose encoding the text no longer has, is dropped."""
    for bom, codec in ((codecs.BOM_UTF32_LE, "utf-32"), (codecs.BOM_UTF32_BE, "utf-32"),
                       (codecs.BOM_UTF8, "utf-8-sig"), (codecs.BOM_UTF16_LE, "utf-16"),
                       (codecs.BOM_UTF16_BE, "utf-16")):
        if data.startswith(bom):
            text = data.decode(codec, errors="replace")
            return re.sub(r"^\s*<\?xml[^>]*\?>", "", text, count=1)
    return data.decode("utf-8", errors="replace")


def is_xacro(data: bytes) -> bool:
    """Whether a file needs xacro: the namespace, a macro element or a substitution."""
    return _XACRO_MARKUP.search(data) is not None


def read_urdf(path: Path, xacro_args: Mapping[str, str] | None = None,
              package_dirs: Mapping[str, Path] | None = None) -> str:
    """The URDF XML of ``path`` (expanded by xacro if it is xacro), checked by ``check_xml``.

    Raises SymkinError (one line) for anything refused or failing."""
    source = str(path)
    data = _read(path, source)
    check_xml(data, source)
    xacro_args = dict(xacro_args or {})
    package_dirs = {k: Path(v) for k, v in (package_dirs or {}).items()}
    if not is_xacro(_text(data).encode("utf-8")):
        if xacro_args:
            name = next(iter(xacro_args))
            raise SymkinError(f"{source}: --xacro-arg {name}: the file is plain URDF (no "
                              "xacro markup), it has no arguments")
        return _text(data)
    for package, folder in package_dirs.items():
        if not folder.is_dir():
            raise SymkinError(f"--package-dir {package}={folder}: not a folder")
    request = {"path": str(path.resolve()), "args": xacro_args,
               "packages": {k: str(v.resolve()) for k, v in package_dirs.items()},
               "max_bytes": MAX_BYTES, "cpu_seconds": int(XACRO_SECONDS),
               "memory": XACRO_MEMORY}
    # isolated (-I: no PYTHON* variables, no user site, no current folder on the path) with a
    # minimal environment: xacro's $(env ...) and $(optenv ...) see only these
    env = {k: v for k, v in os.environ.items() if k in ("PATH", "LANG", "LC_ALL")}
    # the child imports this folder's xacro_child and xml_check as top-level modules, not
    # symkin's package (which would load SymPy: a second of start-up)
    here = str(Path(__file__).resolve().parent)
    try:
        done = subprocess.run([sys.executable, "-I", "-c",
                               "import sys; sys.path.insert(0, sys.argv[1]); "
                               "from xacro_child import main; main()", here],
                              input=json.dumps(request).encode(), capture_output=True,
                              timeout=XACRO_SECONDS, env=env)
    except subprocess.TimeoutExpired:
        raise SymkinError(f"{source}: xacro did not finish within {XACRO_SECONDS:g} s (a "
                          "macro that recurses without end?)") from None
    if done.returncode != 0:
        message = done.stdout.decode("utf-8", errors="replace").strip().splitlines()
        if message and message[-1].startswith("symkin-xacro-error: "):
            raise SymkinError(f"{source}: xacro: {message[-1].split(': ', 1)[1]}")
        why = "ran out of time or memory" if done.returncode < 0 else \
            f"failed ({done.stderr.decode('utf-8', errors='replace').strip()[-200:]!r})"
        raise SymkinError(f"{source}: xacro {why}")
    out = done.stdout
    if len(out) > MAX_BYTES:
        raise SymkinError(f"{source}: xacro's output is larger than {MAX_BYTES:,} bytes")
    check_xml(out, f"{source} (after xacro)")
    return out.decode("utf-8", errors="replace")
