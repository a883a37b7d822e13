"""The machine a benchmark run measured on: date, CPU, cores, and the versions of Python, the
libraries and the compilers (the header of benchmarks/results.md)."""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import numpy as np
import sympy as sp

__all__ = ["machine_facts"]


def _tool_version(argv: list[str]) -> str:
    try:
        out = subprocess.run(argv, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "not found"
    return out.splitlines()[0].strip() if out else "?"


def _package_version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def machine_facts() -> dict[str, str]:
    """{what: value} of the machine and the tools, in the order results.md lists them."""
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "machine": f"{platform.system()} {platform.release()}, {platform.machine()}, "
                   f"{os.cpu_count()} cores ({cpu})",
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "sympy": sp.__version__,
        "symforce": _package_version("symforce"),
        "casadi": _package_version("casadi"),
        "gcc": _tool_version(["gcc", "--version"]),
        "g++": _tool_version(["g++", "--version"]),
    }
