"""Every example of README.md and of the documentation's pages runs verbatim, as a reader
would paste it, and says what it really prints (see ``tests/docs/examples.py`` for what each
kind of block is). One test per page: its blocks run in order in one scratch folder, so a
later block may use what an earlier one wrote, and pages run apart from each other (in
parallel, too)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from symkin import derive, load_robot
from tests.conftest import require_tool
from tests.docs import examples

PAGES = [page for page in examples.pages()
         if any(lang in examples.RUN for _, lang, _ in examples.blocks(page))]


def _expect(value, text: str) -> None:
    """``value`` prints as the page shows it (``repr``, as the interpreter echoes it: the
    same digits, the line breaks and spaces aside), not merely close to it."""
    printed = repr(value)
    assert "".join(printed.split()) == "".join(text.split()), \
        f"it prints {printed}, the page shows {text}"


def _run_console(where: str, block: str, scratch: Path) -> None:
    page = where.rpartition(":")[0]
    for command, expected in examples.commands(block):
        if (page, command) in examples.ELSEWHERE:
            continue  # run once, by the test module that reads its output
        if command.split()[0] in ("cc", "gcc"):
            require_tool(command.split()[0])
        result = subprocess.run(command, shell=True, cwd=scratch, env=examples.environment(),
                                capture_output=True, text=True, timeout=600)
        assert result.returncode == 0, f"{where}: {command}\n{result.stderr}{result.stdout}"
        actual = (result.stderr + result.stdout).splitlines()
        assert examples.matches(expected, result.stdout.splitlines()) or \
            examples.matches(expected, actual), (
                f"{where}: {command}\nexpected:\n" + "\n".join(expected)
                + "\ngot:\n" + result.stderr + result.stdout)


def _run_python(where: str, block: str, scratch: Path, monkeypatch) -> None:
    for folder in sorted((scratch / "generated").iterdir()):
        monkeypatch.syspath_prepend(str(folder))
    before = set(sys.modules)
    try:
        code = compile(examples.instrumented(block), where, "exec")
        exec(code, {"_expect": _expect, "__name__": "__example__"})  # noqa: S102
    finally:
        # the generated modules a block imported belong to this scratch folder only
        for module in set(sys.modules) - before:
            if str(scratch) in (getattr(sys.modules[module], "__file__", None) or ""):
                del sys.modules[module]


@pytest.mark.parametrize("page", PAGES, ids=[examples.name(p) for p in PAGES])
def test_page_examples_run_and_print_what_they_show(page, tmp_path, monkeypatch):
    scratch = examples.prepare_scratch(tmp_path, page)
    monkeypatch.chdir(scratch)
    for line, lang, body in examples.blocks(page):
        where = f"{examples.name(page)}:{line}"
        if lang == "console":
            _run_console(where, body, scratch)
        elif lang == "python":
            _run_python(where, body, scratch, monkeypatch)


@pytest.mark.parametrize("page, command", list(examples.ELSEWHERE))
def test_a_command_run_elsewhere_is_on_its_page_and_run_there(page, command):
    examples.documented(page, command)  # raises if the page no longer shows it
    runner = examples.ROOT / examples.ELSEWHERE[page, command]
    text = runner.read_text()
    assert f'"{page}"' in text and f'"{command}"' in text and "examples.documented(" in text, \
        runner


def test_every_block_is_of_a_known_kind():
    for page in examples.pages():
        for line, lang, _ in examples.blocks(page):
            assert lang in examples.RUN + examples.NOT_RUN, \
                f"{examples.name(page)}:{line}: a ```{lang} block is neither run nor known"


def test_every_c_block_is_compiled_and_run_by_a_later_command():
    found = 0
    for page in examples.pages():
        page_blocks = examples.blocks(page)
        for i, (line, lang, body) in enumerate(page_blocks):
            if lang != "c":
                continue
            file = examples.c_file(body)
            where = f"{examples.name(page)}:{line}"
            assert file, f"{where}: a c block's first line names its file (/* demo.c: ... */)"
            later = [command for _, other, text in page_blocks[i + 1:] if other == "console"
                     for command, _ in examples.commands(text)]
            assert any(re.search(rf"\b(cc|gcc)\b.*\s{re.escape(file)}\b.*&& \./", command)
                       for command in later), f"{where}: no console command compiles {file}"
            found += 1
    assert found >= 2  # the README's end-to-end example and the firmware's tick


def test_python_examples_check_their_printed_values():
    checks = sum(examples.instrumented(body).count("_expect(")
                 for page in examples.pages() for _, _, body in examples.blocks(page, "python"))
    assert checks >= 7


def test_a_shown_value_is_what_the_example_prints_not_a_rounding_of_it():
    """The CasADi example's _prepared result printed 5.00050008e-01 under a page that showed
    0.50005, and passed within 1e-7."""
    _expect(np.array([0.500050008, 0.0, -2.50041673e-04]),
            "array([ 5.00050008e-01,  0.00000000e+00,\n -2.50041673e-04])")
    with pytest.raises(AssertionError, match="it prints array"):
        _expect(np.array([0.500050008, 0.0, -2.50041673e-04]), "array([ 0.50005,  0., -0.00025])")
    with pytest.raises(AssertionError):
        _expect((1000, 3), "(1000, 4)")


def test_toml_examples_derive_and_check(tmp_path):
    descriptions = examples.toml_blocks()
    assert {re.search(r'^name = "(\w+)"', d, re.M).group(1) for d in descriptions} >= \
        {"mybot", "kart"}
    env = examples.environment()
    for text in descriptions:
        robot = re.search(r'^name = "(\w+)"', text, re.M).group(1)
        path = tmp_path / f"{robot}.toml"
        path.write_text(text, encoding="utf-8")
        for argv in (["derive", str(path), "--out", str(tmp_path / "out")],
                     ["check", str(path), "--generated", str(tmp_path / "out")]):
            result = subprocess.run([sys.executable, "-m", "symkin", *argv], env=env,
                                    capture_output=True, text=True, timeout=600)
            assert result.returncode == 0, f"{robot}: {argv}\n{result.stderr}{result.stdout}"


def test_the_description_example_has_what_it_explains(tmp_path):
    block = next(b for b in examples.toml_blocks() if 'name = "mybot"' in b)
    path = tmp_path / "mybot.toml"
    path.write_text(block, encoding="utf-8")
    robot = load_robot(path)
    assert [w.name for w in robot.wheels] == ["left", "right"]
    assert robot.calibration and robot.physics
    assert derive(robot).structure.campion_type == (2, 0)


# ------------------------------------------------------------------ prose said once

RUN_OF_WORDS = 10  # words in a row that two places may not share


def _words(page: Path) -> list[str]:
    """The page's prose (no code blocks, directives, tables or headings; links as their
    text), as lower-case words."""
    text = examples.FENCE.sub("", page.read_text(encoding="utf-8"))
    text = re.sub(r"^```\{.*?^```", "", text, flags=re.S | re.M)
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    prose = [line for line in text.splitlines()
             if not line.lstrip().startswith(("|", "#", "<!--"))]
    return re.sub(r"[^\w ]|_", " ", " ".join(prose).lower()).split()


def test_nothing_is_said_twice():
    """Each thing is said in one place: no run of ten words appears twice, on one page or
    across the README and the pages (a phrase repeated within a run's length of itself is
    one phrase)."""
    seen: dict[str, tuple[str, int]] = {}
    twice = []
    for page in examples.pages():
        words = _words(page)
        for i in range(len(words) - RUN_OF_WORDS + 1):
            run = " ".join(words[i:i + RUN_OF_WORDS])
            where = seen.setdefault(run, (examples.name(page), i))
            if where[0] != examples.name(page) or i - where[1] >= RUN_OF_WORDS:
                twice.append(f"{where[0]} and {examples.name(page)}: ... {run} ...")
    assert not twice, "\n".join(twice)


def test_every_link_between_the_pages_resolves():
    problems = [f"{examples.name(page)}: {problem}" for page in examples.pages()
                for link in examples.links(page)
                if (problem := examples.link_problem(page, link))]
    assert not problems, "\n".join(problems)
