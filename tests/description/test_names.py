"""Reserved names: the lists in symkin.description.names against what the compilers, the
Python interpreter, the templates and the generated headers actually define."""

from __future__ import annotations

import builtins
import re
import subprocess

import pytest

from symkin.description import names
from symkin.description.names import (
    GENERATED_FUNCTIONS,
    HEADER_MACRO_SUFFIXES,
    RESERVED,
    check_generated_clash,
    check_identifier,
    header_macros,
)
from symkin.printing.functions import function_specs
from tests.conftest import PRESETS, ROOT, model_of, require_tool

# (compiler, language and flags): every mode the header is promised to compile in, plus the
# feature-test macros a firmware or POSIX program may define before including it
MATH_MODES = [
    ("gcc", ["-x", "c", "-std=c99"]),
    ("gcc", ["-x", "c", "-std=c11"]),
    ("gcc", ["-x", "c"]),  # gnu17, gcc's default
    ("gcc", ["-x", "c", "-std=gnu11"]),
    ("gcc", ["-x", "c", "-D_GNU_SOURCE"]),
    ("gcc", ["-x", "c", "-std=c99", "-D_GNU_SOURCE"]),
    ("gcc", ["-x", "c", "-std=c99", "-D_DEFAULT_SOURCE"]),
    ("gcc", ["-x", "c", "-std=c99", "-D_XOPEN_SOURCE=700"]),
    ("g++", ["-x", "c++", "-std=gnu++17"]),
    ("g++", ["-x", "c++", "-std=c++17"]),
    ("g++", ["-x", "c++", "-std=c++17", "-D_GNU_SOURCE"]),
    ("g++", ["-x", "c++", "-std=c++17", "-D_DEFAULT_SOURCE"]),
    ("g++", ["-x", "c++", "-std=c++17", "-D_XOPEN_SOURCE=700"]),
    ("arm-none-eabi-gcc", ["-x", "c", "-std=c99"]),  # newlib, the firmware toolchain
    ("arm-none-eabi-gcc", ["-x", "c"]),
    ("arm-none-eabi-gcc", ["-x", "c", "-D_GNU_SOURCE"]),
]
_OBJECT_MACRO = re.compile(r"^#define ([A-Za-z][A-Za-z0-9_]*)(?: |$)", re.MULTILINE)


def _user_identifier(name: str) -> bool:
    """Whether a user could choose ``name`` if it were not reserved."""
    return "__" not in name and len(name) <= names.MAX_LENGTH


def object_like_macros(compiler: str, flags: list[str]) -> set[str]:
    """The object-like macros defined after ``#include <math.h>`` (the compiler's own
    predefined macros included) that match the user-identifier rule."""
    result = subprocess.run([require_tool(compiler), *flags, "-dM", "-E", "-"],
                            input="#include <math.h>\n", capture_output=True, text=True,
                            check=True)
    return {m for m in _OBJECT_MACRO.findall(result.stdout) if _user_identifier(m)}


@pytest.mark.parametrize(("compiler", "flags"), MATH_MODES,
                         ids=[f"{c} {' '.join(f)}" for c, f in MATH_MODES])
def test_every_math_h_macro_a_user_could_name_is_reserved(compiler, flags):
    macros = object_like_macros(compiler, flags)
    assert {"HUGE_VAL", "NAN", "INFINITY"} <= macros  # <math.h> was read
    assert sorted(macros - RESERVED) == []


def test_the_gnu_modes_are_why_m_e_is_reserved():
    iso = object_like_macros("gcc", ["-x", "c", "-std=c99"])
    gnu = object_like_macros("gcc", ["-x", "c"])
    cpp = object_like_macros("g++", ["-x", "c++", "-std=c++17"])
    assert "M_E" not in iso and {"M_E", "M_PI_2", "linux", "unix"} <= gnu
    assert {"M_E", "EXIT_SUCCESS", "RAND_MAX"} <= cpp


def test_the_listed_python_builtins_cover_the_interpreters():
    listed = names._PYTHON_BUILTINS_LISTED
    assert sorted(n for n in dir(builtins) if not n.startswith("_") and n not in listed) == []


def test_messages_say_which_language_or_what_reserves_a_name():
    expected = {
        "M_E": "'M_E' is reserved: a macro of <math.h> (GNU/POSIX)",
        "M_PI_2": "'M_PI_2' is reserved: a macro of <math.h> (GNU/POSIX)",
        "M_PIf128": "'M_PIf128' is reserved: a macro of <math.h> (GNU/POSIX)",
        "NAN": "'NAN' is reserved: a macro of <math.h> (ISO C)",
        "EXIT_SUCCESS": "'EXIT_SUCCESS' is reserved: a macro of <math.h> in C++ (via <stdlib.h>)",
        "M_TWOPI": "'M_TWOPI' is reserved: a macro of newlib's <math.h> (arm-none-eabi)",
        "DOMAIN": "'DOMAIN' is reserved: a macro of <math.h> in other C libraries "
                  "(older glibc, macOS, MSVC)",
        "linux": "'linux' is reserved: a macro the compiler predefines (GNU modes)",
        "for": "'for' is reserved: a C keyword",
        "typeof": "'typeof' is reserved: a C keyword",
        "class": "'class' is reserved: a C++ keyword",
        "lambda": "'lambda' is reserved: a Python keyword",
        "len": "'len' is reserved: a Python builtin",
        "TypeError": "'TypeError' is reserved: a Python builtin",
        "isfinite": "'isfinite' is reserved: a C library function or name",
        "pi": "'pi' is reserved: a name of the expression language",
        "twist": "'twist' is reserved: an argument or local of the generated C functions",
        "sym": "'sym' is reserved: a name of the generated NumPy/CasADi modules",
        "fk_local": "'fk_local' is reserved: a name of the generated NumPy/CasADi modules",
    }
    assert {n: check_identifier(n) for n in expected} == expected


@pytest.mark.parametrize("name", ["M_E2", "PI", "E", "HUGE2", "M_PI_3", "linux2", "Len",
                                  "mybot_gain", "mybot_OK", "MYBOT", "steer_front", "r", "L"])
def test_names_that_only_resemble_reserved_ones_are_legal(name):
    assert check_identifier(name) is None
    assert check_generated_clash(name, "mybot") is None


@pytest.mark.parametrize(("name", "message"), [
    ("MYBOT_OK", "'MYBOT_OK' is reserved: a macro of the generated header mybot.h"),
    ("MYBOT_REAL", "'MYBOT_REAL' is reserved: a macro of the generated header mybot.h"),
    ("MYBOT_H", "'MYBOT_H' is reserved: a macro of the generated header mybot.h"),
    ("MYBOT_NONNULL", "'MYBOT_NONNULL' is reserved: a macro of the generated header mybot.h"),
    ("MYBOT_GAIN", "'MYBOT_GAIN' is reserved: names starting with 'MYBOT_' are the macro "
                   "namespace of the generated header mybot.h"),
    ("mybot_params_t", "'mybot_params_t' is reserved: the parameter type of the generated "
                       "header mybot.h"),
    ("mybot_params_default", "'mybot_params_default' is reserved: a function of the "
                             "generated header mybot.h"),
    ("mybot_ik_local", "'mybot_ik_local' is reserved: a function of the generated header "
                       "mybot.h"),
    ("mybot_euler_step", "'mybot_euler_step' is reserved: a function of the generated header "
                         "mybot.h"),
    ("mybot_prepared_t", "'mybot_prepared_t' is reserved: the prepared-values type "
                         "(parameter stage) of the generated header mybot.h"),
    ("mybot_prepare", "'mybot_prepare' is reserved: the parameter stage of the generated "
                      "header mybot.h"),
    ("mybot_dfdu_prepared", "'mybot_dfdu_prepared' is reserved: a prepared function "
                            "(parameter stage) of the generated header mybot.h"),
])
def test_the_generated_headers_own_names_are_refused(name, message):
    assert check_generated_clash(name, "mybot") == message


def test_a_robot_name_as_written_gives_the_lower_case_identifiers():
    assert check_generated_clash("MyBot_fk_local", "MyBot") is not None
    assert check_generated_clash("mybot_fk_local", "MyBot") is None  # C is case-sensitive
    assert check_generated_clash("MYBOT_OK", "MyBot") is not None


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name", PRESETS)
def test_header_macros_lists_every_macro_the_header_defines(name, precision):
    from symkin.targets import c as c_target

    ((_, text),) = c_target.render(model_of(name), precision)
    defined = set(re.findall(r"^#define (\w+)", text, re.MULTILINE))
    tested = set(re.findall(r"^#if(?:n?def)? (\w+)", text, re.MULTILINE)) | set(
        re.findall(r"defined\((\w+)\)", text))  # the macros a user may define
    prefixed = {m for m in tested if m.startswith(f"{name.upper()}_")}
    # the contact IK's status and tolerance exist where some twist is not achievable only
    partial = {f"{name.upper()}_{m}" for m in ("ERR_UNACHIEVABLE", "ACHIEVABLE_RTOL")}
    if any(spec.unachievable for spec in function_specs(model_of(name))):
        partial = set()
    assert defined | prefixed == set(header_macros(name)) - partial
    assert all(m.startswith(f"{name.upper()}_") for m in defined)


def test_no_robot_name_makes_a_header_macro_that_a_library_defines():
    """A header macro is <ROBOT>_<suffix>: no reserved macro ends in one of the suffixes, so
    no robot name can collide with <math.h> or the compiler."""
    macro_groups = [group for why, group in names.RESERVED_GROUPS if "macro" in why]
    clashes = [m for group in macro_groups for m in group for s in HEADER_MACRO_SUFFIXES
               if m.endswith(f"_{s}") and check_identifier(m[:-len(s) - 1].lower()) is None]
    assert clashes == []


@pytest.mark.parametrize("name, steered", [("diffdrive", False), ("swerve4", True)])
def test_generated_functions_are_the_specs_and_euler_step(name, steered):
    """The header's functions are the specs' and euler_step; wheel_angles exists for robots
    with steered wheels only (its name is reserved for every robot)."""
    specs = [s.name for s in function_specs(model_of(name))]
    expected = [f for f in GENERATED_FUNCTIONS if steered or f != "wheel_angles"]
    assert expected == [*specs, "euler_step"]
    assert ("wheel_angles" in specs) is steered


def _bound(text: str) -> set[str]:
    """Names a block of Python binds: assignments, function arguments, for-loop variables
    (Jinja placeholders, which start with '{', and names starting with '_' left out)."""
    found = set(re.findall(r"^\s*([A-Za-z]\w*)\s*=[^=]", text, re.MULTILINE))
    for arguments in re.findall(r"^\s*def [^(\n]*\(([^)]*)\):", text, re.MULTILINE):
        found |= {a.split("=")[0].strip() for a in arguments.split(",")
                  if re.fullmatch(r"\s*[A-Za-z]\w*\s*(=.*)?", a)}
    for targets in re.findall(r"^\s*for ([A-Za-z]\w*(?:, [A-Za-z]\w*)*) in ", text,
                              re.MULTILINE):
        found |= {n.strip() for n in targets.split(",")}
    return found


def _without_docstrings(text: str) -> str:
    return re.sub(r'"""(?:.|\n)*?"""', '""', text)


def module_and_public_names(text: str) -> set[str]:
    """A module template's globals (assignments, functions, classes, imports at column 0) and
    what its public functions bind; the private helpers' locals (``_array(value, size,
    name)``) share no scope with a user's name and are not reserved."""
    text = _without_docstrings(text)
    found = set(re.findall(r"^([A-Za-z]\w*)\s*=[^=]", text, re.MULTILINE))
    found |= set(re.findall(r"^(?:def|class) ([A-Za-z]\w*)\b", text, re.MULTILINE))
    for module, alias in re.findall(r"^import (\w+)(?: as (\w+))?", text, re.MULTILINE):
        found.add(alias or module)
    found |= set(re.findall(r"^from \S+ import (\w+)", text, re.MULTILINE))
    for block in re.findall(r"^def [A-Za-z]\w*\(.*?(?=^\S)", text + "\nEND",
                            re.MULTILINE | re.DOTALL):
        found |= _bound(block)
    return found


@pytest.mark.parametrize(("template", "expected"), [
    ("numpy/ROBOT_numpy.py.jinja", {"np", "PARAM_NAMES", "DEFAULT_PARAMS", "N_INPUTS"}),
    ("casadi/ROBOT_casadi.py.jinja", {"ca", "Path", "N_PARAMS", "params_vector", "functions",
                                      "save", "kind", "folder", "params", "sym"}),
])
def test_the_python_modules_globals_and_public_locals_are_reserved(template, expected):
    bound = module_and_public_names((ROOT / "templates" / template).read_text())
    assert expected <= bound  # the parser sees the template's names
    assert sorted(n for n in bound if n not in RESERVED) == []


@pytest.mark.parametrize(("template", "expected"), [
    ("numpy/macros.jinja", {"p"}),
    ("casadi/macros.jinja", {"sym", "out"}),
])
def test_every_name_the_generated_python_functions_bind_is_reserved(template, expected):
    """The generated functions bind the user's names as locals: their other names must be
    reserved (a parameter named 'p' would overwrite the parameter dict)."""
    bound = _bound(_without_docstrings((ROOT / "templates" / template).read_text()))
    assert expected <= bound
    assert sorted(n for n in bound if n not in RESERVED) == []
    # what the builders bind through a template variable: the parameters or prepared values
    assert {"params", "prepared", "pp"} <= RESERVED
