"""Figures in the format their suffix names, reproducible bytes, and simulate's outputs written
as one set (--csv and --plot: both or neither)."""

import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from symkin import SymkinError
from symkin.cli import main
from symkin.sim import plots

SIGNATURES = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF-", "svg": b"<?xml"}

FIGURE = """
import numpy as np
from symkin.sim import plots

t = np.linspace(0.0, 2.0 * np.pi, 50)
poses = np.column_stack([np.sin(t), 1.0 - np.cos(t), t])
corners = np.array([[-0.2, -0.1], [0.2, -0.1], [0.2, 0.1], [-0.2, 0.1]])


def figure(fmt):
    return plots.plot_paths("a circle", [("ideal", poses), ("run", poses * 1.01)], corners,
                            fmt=fmt)
"""


def _figure(fmt: str) -> bytes:
    scope: dict = {}
    exec(FIGURE, scope)
    return scope["figure"](fmt)


def _leftovers(folder):
    return sorted(p.name for p in folder.rglob("*") if p.name.startswith("."))


@pytest.mark.parametrize("fmt", ["png", "pdf", "svg"])
def test_each_format_is_what_its_name_says(fmt):
    data = _figure(fmt)
    assert data.startswith(SIGNATURES[fmt]) and len(data) > 5000
    if fmt == "svg":
        assert ET.fromstring(data).tag == "{http://www.w3.org/2000/svg}svg"
    if fmt == "pdf":
        assert data.rstrip().endswith(b"%%EOF") and b"CreationDate" not in data


def test_figures_are_byte_identical_across_runs():
    """Within a process and in a fresh interpreter (no dates, no random ids)."""
    here = {fmt: _figure(fmt) for fmt in SIGNATURES}
    assert here == {fmt: _figure(fmt) for fmt in SIGNATURES}
    code = FIGURE + "\nimport sys\nfor f in ('png', 'pdf', 'svg'):\n" \
        "    data = figure(f)\n    sys.stdout.buffer.write(len(data).to_bytes(8, 'big') + data)\n"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, check=True).stdout
    fresh = {}
    for fmt in SIGNATURES:
        size = int.from_bytes(out[:8], "big")
        fresh[fmt], out = out[8:8 + size], out[8 + size:]
    assert fresh == here


@pytest.mark.parametrize(("name", "fmt"), [("a.png", "png"), ("b.PDF", "pdf"), ("c.svg", "svg"),
                                           ("d.tar.svg", "svg")])
def test_figure_format_follows_the_suffix(name, fmt):
    assert plots.figure_format(name) == fmt


@pytest.mark.parametrize("name", ["x.jpg", "x", "x.png.bak", "x.eps"])
def test_other_suffixes_are_refused(name):
    suffix = name[name.rfind("."):] if "." in name else ""
    with pytest.raises(SymkinError) as info:
        plots.figure_format(name)
    assert str(info.value) == (f"--plot {name}: unsupported figure format {suffix!r} (use "
                               ".png, .pdf or .svg)")


def test_simulate_writes_the_format_of_the_suffix(capsys, tmp_path):
    for fmt in SIGNATURES:
        path = tmp_path / f"path.{fmt}"
        assert main(["simulate", "tricycle", "--primitive", "left_30deg", "--plot", str(path),
                     "-q"]) == 0
        assert path.read_bytes().startswith(SIGNATURES[fmt])
        assert capsys.readouterr().out.splitlines()[-1] == str(path)
    assert _leftovers(tmp_path) == []


def test_a_bad_suffix_is_refused_before_any_simulation(capsys, tmp_path, monkeypatch):
    from symkin.verify import check

    def no_simulation(*args, **kwargs):
        raise AssertionError("the simulation ran")

    monkeypatch.setattr(check, "numpy_target", no_simulation)
    monkeypatch.setattr("symkin.sim.study.run_trajectory", no_simulation)
    plot = tmp_path / "x.jpg"
    code = main(["simulate", "diffdrive", "--trajectory", "circle", "--csv",
                 str(tmp_path / "x.csv"), "--plot", str(plot)])
    _, err = capsys.readouterr()
    assert code == 2
    assert err == (f"symkin: error: --plot {plot}: unsupported figure format '.jpg' (use .png, "
                   ".pdf or .svg)\n")
    assert list(tmp_path.iterdir()) == []


def test_csv_and_plot_are_written_together_or_not_at_all(capsys, tmp_path):
    csv, plot = tmp_path / "run.csv", tmp_path / "run.png"
    plot.mkdir()  # a folder where the figure should go
    argv = ["simulate", "diffdrive", "--trajectory", "circle", "--csv", str(csv),
            "--plot", str(plot), "-q"]
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2 and err == f"symkin: error: {plot}: exists and is not a file\n"
    assert not csv.exists() and list(plot.iterdir()) == [] and _leftovers(tmp_path) == []
    plot.rmdir()
    assert main(argv) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-2:] == [str(csv), str(plot)]
    data = np.genfromtxt(csv, delimiter=",", names=True)
    assert data.dtype.names == ("t", "x", "y", "theta", "x_ref", "y_ref", "theta_ref")
    assert len(data) == 1001 and data["t"][-1] == 10.0
    # the last row is the final pose printed, the reference is the circle of radius 1
    x, y, theta = (float(v) for v in re.findall(r"= (-?[0-9.]+)", out[-3]))
    assert (data["x"][-1], data["y"][-1], data["theta"][-1]) == pytest.approx(
        (x, y, theta), abs=1e-6)
    assert np.allclose(np.hypot(data["x_ref"], data["y_ref"] - 1.0), 1.0)
    assert plot.read_bytes().startswith(SIGNATURES["png"]) and _leftovers(tmp_path) == []


def test_csv_and_plot_on_one_file_are_refused(capsys, tmp_path):
    path = tmp_path / "same.png"
    code = main(["simulate", "diffdrive", "--primitive", "forward", "--csv", str(path),
                 "--plot", str(path)])
    assert code == 2 and "--csv and --plot name the same file" in capsys.readouterr().err
    assert not path.exists()
