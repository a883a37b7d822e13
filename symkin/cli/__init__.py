"""Command line: ``symkin list | import FILE | show ROBOT | derive ROBOT [--emit ...] ...``.

One module per command (``add_parser`` declares its options, ``run`` parses what is left,
calls the library and prints); ``common`` holds the shared parent parsers. User mistakes
(unknown robot or target, invalid description, a destination that cannot be written) print
one line on stderr and exit with code 2; no traceback.
"""

from __future__ import annotations

import argparse
import gc
import os
import re
import signal
import sys

from symkin import __version__
from symkin.cli import calibrate, check, derive, import_, list_, paper, show, simulate, verify_doc
from symkin.cli.common import parents
from symkin.errors import SymkinError
from symkin.files import Terminated, raise_terminated, redeliver_swallowed_signals

__all__ = ["main", "build_parser"]

# the commands in the order ``symkin --help`` lists them
COMMANDS = (list_, import_, show, derive, simulate, calibrate, paper, verify_doc, check)


def build_parser() -> argparse.ArgumentParser:
    """The ``symkin`` parser with every command (the docs print each command's help)."""
    parser = argparse.ArgumentParser(
        prog="symkin",
        description="Symbolic kinematics of wheeled mobile robots: derive once, export "
        "NumPy, C, CasADi and LaTeX from a wheel-by-wheel description.",
    )
    parser.add_argument("--version", action="version", version=f"symkin {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    shared = parents()
    for command in COMMANDS:
        command.add_parser(sub, shared)
    return parser


# options whose value may start with '-' ("-1deg", "-0.5"): argparse would take it for an option
_SIGNED_OPTIONS = ("--misalign-spread", "--dt", "--T", "--samples", "--seed", "--swedish",
                   "--time-offset")


def _join_signed_values(argv: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in _SIGNED_OPTIONS and i + 1 < len(argv) and \
                re.match(r"-[0-9.]", argv[i + 1]):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    """The ``symkin`` command; ``argv`` None: this process is the command (its arguments
    are ``sys.argv``), and it ends when ``main`` returns."""
    program = argv is None
    argv = sys.argv[1:] if argv is None else list(argv)
    if program:
        # what is alive now (modules, SymPy's tables) lives until the process ends: the
        # collector need not traverse it again and again while a model is derived
        gc.freeze()
    try:
        return _main(argv)
    finally:
        if program:
            # nor once more at exit (a tenth of a second for a derived model): the process
            # ends now and the system frees its memory
            gc.freeze()


def _main(argv: list[str]) -> int:
    # SIGTERM unwinds like SIGINT does, so temporary files and folders are removed; a signal
    # while the command line is read ends the run as one while it works does
    signal.signal(signal.SIGTERM, raise_terminated)
    redeliver_swallowed_signals()
    try:
        args = build_parser().parse_args(_join_signed_values(argv))
        return int(args.func(args))
    except SymkinError as exc:
        print(f"symkin: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head`: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as exc:  # an output folder that is a file, read-only, full disk, ...
        where = exc.filename or ""
        print(f"symkin: error: {where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("symkin: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("symkin: terminated", file=sys.stderr)
        return 143
    except Exception as exc:
        # a signal while a module is imported may come out wrapped: Python turns what a
        # class body's __set_name__ raises (a dataclass field) into a RuntimeError, and what
        # interrupts a C extension's initialisation (matplotlib._image) into an ImportError
        signalled = _signal_behind(exc)
        if signalled is None:
            raise
        interrupted = isinstance(signalled, KeyboardInterrupt)
        print(f"symkin: {'interrupted' if interrupted else 'terminated'}", file=sys.stderr)
        return 130 if interrupted else 143


def _signal_behind(exc: BaseException) -> BaseException | None:
    """The KeyboardInterrupt or Terminated that caused ``exc`` (through its causes), if any."""
    seen: set[int] = set()
    cause = exc.__cause__ or exc.__context__
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, (KeyboardInterrupt, Terminated)):
            return cause
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
    return None
