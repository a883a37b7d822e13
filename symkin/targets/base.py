"""The Target contract and the registry of targets.

A target turns a derived model into files (``Target.files``). It may refuse a robot it cannot
describe (``Target.applies``: the one-line reason, or None), reserve names a user may not
give (``Target.reserved``), take options (``Target.Options``, a frozen dataclass) and offer
runners to ``symkin check`` (``Target.runners``): objects that call the generated functions
one sample at a time, or compare what the file says with the model. How to add a target:
``symkin/targets/README.md``.

The registry is ordered: ``--emit all`` renders in this order and ``generated/`` depends on it.
It maps a name to the module that defines the target's ``TARGET``, imported only when the
target is used, so ``derive --emit c`` imports neither CasADi's target nor MuJoCo's; the help
texts and ``CHECK_TARGETS`` come from the entries alone (no import).
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

from symkin.errors import SymkinError

if TYPE_CHECKING:
    import numpy as np

    from symkin.derivation.model import KinematicModel
    from symkin.description.schema import Robot
    from symkin.printing.lowered import Lowered
    from symkin.printing.spec import FunctionSpec
    from symkin.targets.render import Provenance

__all__ = ["Target", "TargetNotApplicable", "NoOptions", "Runner", "BrokenRunner", "Comparison",
           "Entry", "discover", "register", "unregister", "names", "entry", "get", "check_names",
           "Files", "load_module", "LiveNames", "flags_ignored", "warns_unachievable"]

Files = list[tuple[str, str]]  # (file name, text), the name relative to DIR/<robot>/


class TargetNotApplicable(SymkinError):
    """A target that cannot describe this robot (no ROS 2 controller drives it): the message
    says why, in one line. ``--emit all`` skips such a target with a notice."""


@dataclass(frozen=True)
class NoOptions:
    """The options of a target that takes none."""


@dataclass(frozen=True)
class Comparison:
    """One row of ``symkin check`` that a runner computes itself: ``got`` (what the file says)
    against ``expected`` (the model's), within ``tolerance`` (relative, max-norm); any
    ``problems`` (one line each) make the row fail and are shown as notices."""

    check: str
    got: Any  # np.ndarray
    expected: Any  # np.ndarray
    tolerance: float
    problems: tuple[str, ...] = ()


class Runner(Protocol):
    """What ``symkin check`` needs of a target's runner. ``name`` is its column in the table.

    A runner of generated functions sets ``functions = True`` and implements ``call``: one
    sample of ``spec`` (arguments in its order, parameters by name), returning (status,
    value), status 0 on success (else the C error code). ``comparisons`` (optional) returns
    the rows it checks itself (MJCF: the wheel rows read back), ``defaults`` (optional) the
    parameter defaults the file carries (None: it carries none), which must be the
    description's.
    """

    name: str
    functions: bool

    def call(self, spec: FunctionSpec, args: list, params: dict, prepared: bool = False
             ) -> tuple[int, np.ndarray]: ...

    def comparisons(self) -> list[Comparison]: ...

    def defaults(self) -> dict[str, float] | None: ...

    def reports_unachievable(self, spec: FunctionSpec, args: list, params: dict,
                             prepared: bool = False) -> bool:
        """Whether the target says that the IK ``spec`` at this sample was asked for a twist
        its contact inverse cannot achieve (C: ``ERR_UNACHIEVABLE``; the Python modules:
        ``TwistNotAchievableWarning``). Only a runner of a contact inverse is asked."""
        ...


class Target:
    """One target. Subclass it, set the class attributes and implement ``files``.

    ``name``: what ``--emit`` takes; ``summary``: one line for documentation; ``Options``: a
    frozen dataclass of the target's options (its fields are taken by name from
    ``EmitOptions``); ``reserved``: (why, names) groups a user name may not take because the
    target's output binds them (a built-in target reads them from its folder's
    ``reserved.toml``, which ``symkin.description.names`` reads too); ``marker``: text every
    current file of the target contains (check refuses a file without it).
    """

    name: ClassVar[str]
    summary: ClassVar[str] = ""
    Options: ClassVar[type] = NoOptions
    reserved: ClassVar[tuple[tuple[str, frozenset[str]], ...]] = ()
    # text every file of this symkin's version contains, which check requires of a file it
    # reads back (files from before the parameter stage lack its prepare function)
    marker: ClassVar[str | None] = None

    def files(self, lowered: Lowered, options: Any) -> Files:
        """The files of this target for ``lowered.model``, with ``options`` (an ``Options``)."""
        raise NotImplementedError

    def applies(self, robot: Robot) -> str | None:
        """Why this target cannot describe ``robot`` (one line), or None if it can; decided
        from the description alone, before any derivation."""
        return None

    def check_file(self, robot_name: str) -> str | None:
        """The file ``symkin check`` reads back (in ``DIR/<robot>/``), None without a runner."""
        return None

    def read_provenance(self, text: str) -> Provenance | None:
        """What a file of this target says it was generated from (its preamble); the shared
        grammar of ``targets.render.read_provenance`` unless the target writes another."""
        from symkin.targets.render import read_provenance

        return read_provenance(text)

    def runners(self, model: KinematicModel, path: Path, folder: Path,
                notices: list[str]) -> list[Runner]:
        """The runners of the file at ``path`` (``folder``: scratch space for the check's
        duration); an unavailable one (no compiler, no MuJoCo) is left out with a line in
        ``notices``."""
        return []

    def options(self, given: object) -> Any:
        """This target's ``Options`` from the fields of ``given`` that it has (``EmitOptions``
        or anything with the same attributes)."""
        return self.Options(**{f.name: getattr(given, f.name) for f in fields(self.Options)
                               if hasattr(given, f.name)})


class BrokenRunner:
    """The runner of a file that could not be built (a header that does not compile): every
    call fails, so every row of its column does."""

    functions = True

    def __init__(self, name: str):
        self.name = name

    def call(self, spec: FunctionSpec, args: list, params: dict, prepared: bool = False
             ) -> tuple[int, np.ndarray]:
        import numpy as np

        return -99, np.full(spec.output.shape, np.nan)

    def comparisons(self) -> list[Comparison]:
        return []

    def defaults(self) -> None:
        return None


@dataclass(frozen=True)
class Entry:
    """A registered target: ``module`` defines ``TARGET`` (a ``Target``); ``check``: its place
    in ``symkin check``'s default order, None if check does not run it. Known without
    importing ``module``."""

    name: str
    module: str
    check: int | None = None


def discover(folder: Path, package: str) -> dict[str, Entry]:
    """The targets of a package (``folder``, importable as ``package``): every sub-folder
    with a ``target.toml`` (its ``order`` in ``--emit all``, and ``check``, its place in
    check's default order if check runs it), read without importing the target. This is how
    symkin finds its own targets: a new built-in target is its folder alone."""
    import tomllib

    found = []
    for path in sorted(folder.glob("*/target.toml")):
        name = path.parent.name
        try:
            table = tomllib.loads(path.read_text(encoding="utf-8"))
            order, check = table["order"], table.get("check")
            if not isinstance(order, int) or not (check is None or isinstance(check, int)):
                raise ValueError("order and check are whole numbers")
        except (OSError, KeyError, ValueError) as exc:
            raise SymkinError(f"{path}: not a target's description ({exc})") from None
        found.append((order, Entry(name, f"{package}.{name}", check)))
    return {e.name: e for _, e in sorted(found, key=lambda pair: pair[0])}


# the built-in targets, in --emit all's order (generated/ and its golden test depend on it)
_ENTRIES: dict[str, Entry] = discover(Path(__file__).parent, __package__)


def register(name: str, module: str, check: int | None = None) -> None:
    """Add a target after the built-in ones: ``module`` (importable by that name) defines
    ``TARGET``, a ``Target`` whose ``name`` is ``name``; ``check``: its place among check's
    targets (None: check does not run it). Registering a name again replaces its entry.

    The module is imported now: its ``reserved`` names are refused in descriptions from here
    on (the built-in targets' are read from their folders' ``reserved.toml``)."""
    from symkin.description import names as identifiers

    if not name.isidentifier() or name == "all":
        raise SymkinError(f"target name {name!r}: an identifier other than 'all'")
    previous = _ENTRIES.get(name)
    _ENTRIES[name] = Entry(name, module, check)
    try:
        identifiers.reserve(name, get(name).reserved)
    except BaseException:  # not a target: the registry stays as it was
        if previous is None:
            del _ENTRIES[name]
        else:
            _ENTRIES[name] = previous
        raise


def unregister(name: str) -> None:
    """Remove a target registered with ``register`` (and its reserved names)."""
    from symkin.description import names as identifiers

    _ENTRIES.pop(name, None)
    identifiers.reserve(name, ())


def names() -> list[str]:
    """Every target's name, in the registry's order."""
    return list(_ENTRIES)


def entry(name: str) -> Entry:
    try:
        return _ENTRIES[name]
    except KeyError:
        raise SymkinError(f"unknown target {name!r} (available: {', '.join(_ENTRIES)}, "
                          "or all)") from None


def get(name: str) -> Target:
    """The target ``name`` (its module imported on first use)."""
    e = entry(name)
    target = importlib.import_module(e.module).TARGET
    if target.name != name:
        raise SymkinError(f"{e.module}.TARGET is named {target.name!r}, registered as {name!r}")
    return target


def check_names() -> list[str]:
    """The targets ``symkin check`` runs, in its order."""
    checked = [e for e in _ENTRIES.values() if e.check is not None]
    return [e.name for e in sorted(checked, key=lambda e: e.check)]


def load_module(path: Path) -> ModuleType:
    """Import a generated Python module from its file. The module is not left in
    ``sys.modules`` (it is there only while it executes, as ``dataclasses`` and ``typing``
    expect): importing a thousand generated files holds none of them once they are dropped."""
    name = f"_symkin_generated_{path.stem}_{abs(hash(str(path.resolve())))}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    finally:
        del sys.modules[name]
    return module


class LiveNames(Sequence[str]):
    """A tuple-like view of registry names that follows registrations (``CHECK_TARGETS``)."""

    def __init__(self, source: Any):
        self._source = source

    def __getitem__(self, index: Any) -> Any:
        return tuple(self._source())[index]

    def __len__(self) -> int:
        return len(self._source())

    def __iter__(self) -> Iterator[str]:
        return iter(self._source())

    def __contains__(self, name: object) -> bool:
        return name in self._source()

    def __eq__(self, other: object) -> bool:
        return tuple(self) == (tuple(other) if isinstance(other, Sequence) else other)

    def __hash__(self) -> int:
        return hash(tuple(self))

    def __repr__(self) -> str:
        return repr(tuple(self))


def warns_unachievable(module: ModuleType, call: Callable[[], object]) -> bool:
    """Whether ``call()`` warns the generated ``module``'s ``TwistNotAchievableWarning``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        call()
    return any(issubclass(w.category, module.TwistNotAchievableWarning) for w in caught)


@contextlib.contextmanager
def flags_ignored(module: ModuleType) -> Iterator[None]:
    """A generated Python module's own warnings ignored (SteeringLimitWarning, SingularWarning,
    TwistNotAchievableWarning, where it has them): ``symkin check`` compares the values it
    returns, so an IK angle beyond a steering limit (which C refuses, and the check then
    skips), a non-finite result (which fails the check) or a twist the contact IK cannot
    achieve (whose report check tests on its own) need no warning on top."""
    with warnings.catch_warnings():
        for category in ("SteeringLimitWarning", "SingularWarning", "TwistNotAchievableWarning"):
            if hasattr(module, category):
                warnings.simplefilter("ignore", getattr(module, category))
        yield
