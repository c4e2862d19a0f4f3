from pathlib import Path

import numpy as np
import pytest

from aero_opt.airfoils import load_airfoil, load_points, naca, read_dat, read_point_cloud, write_dat
from aero_opt.errors import AeroOptWarning, GeometryError


def test_selig_round_trip(tmp_path):
    foil = naca("4412", 101)
    p = write_dat(tmp_path / "a.dat", "NACA 4412", foil.coords)
    back = read_dat(p)
    assert back.name == "NACA 4412"
    assert np.allclose(back.coords, foil.coords, atol=1e-10)


def test_lednicer(tmp_path):
    foil = naca("0012", 41)
    up = foil.coords[:21][::-1]
    lo = foil.coords[20:]
    text = "NACA 0012 LEDNICER\n21. 21.\n\n" + "\n".join(f"{x} {y}" for x, y in up) + "\n\n"
    text += "\n".join(f"{x} {y}" for x, y in lo) + "\n"
    (tmp_path / "l.dat").write_text(text)
    back = read_dat(tmp_path / "l.dat")
    assert np.allclose(back.coords, foil.coords, atol=1e-12)


def test_point_cloud_csv_with_header(tmp_path):
    pts = naca("2412", 100).coords[:-1]
    rng = np.random.default_rng(0)
    pts = pts[rng.permutation(len(pts))]
    (tmp_path / "c.csv").write_text("x,y\n" + "\n".join(f"{x},{y}" for x, y in pts))
    assert np.allclose(read_point_cloud(tmp_path / "c.csv"), pts)
    norm = load_points(str(tmp_path / "c.csv"))
    assert norm[:, 0].min() == pytest.approx(0.0, abs=5e-3)
    ordered = load_airfoil(str(tmp_path / "c.csv"))
    assert ordered.max_thickness() == pytest.approx(0.12, abs=3e-3)


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


GOOD = "\n".join(f"{x} {y}" for x, y in naca("0012", 21).coords)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("name\n1 0\n0.5 0.06\nhello world\n0 0\n" + GOOD, r"bad\.dat:4: expected two numbers"),
        ("name\n1 0\n0.5 0.06\n0 0\n", r"at least 10 points"),
        ("name\n" + GOOD.replace("\n", "\nnan 0.1\n", 1), r"bad\.dat:3: coordinate is not finite"),
        ("name\n" + "\n".join(["0.5"] * 12), r"bad\.dat:2: expected two columns"),
        ("name\n" + "\n".join(f"0.5 {k}" for k in range(12)), r"zero chord"),
        ("name\n1 0\n0.8 0.1\n0.6 -0.1\n0.4 0.1\n0.2 -0.1\n0 0\n0.2 0.1\n0.4 -0.1\n0.6 0.1\n0.8 -0.1\n1 0\n",
         r"bad\.dat:\d+: the outline intersects itself"),
        ("", r"empty"),
    ],
)
def test_malformed_dat_names_file_and_line(tmp_path, text, match):
    with pytest.raises(GeometryError, match=match):
        read_dat(_write(tmp_path, "bad.dat", text))


def test_malformed_point_cloud(tmp_path):
    with pytest.raises(GeometryError, match=r"c\.xyz:3: expected two numbers"):
        read_point_cloud(_write(tmp_path, "c.xyz", "0 0\n1 0\nfoo bar\n"))
    with pytest.raises(GeometryError, match=r"c\.xyz:2: expected two columns"):
        read_point_cloud(_write(tmp_path, "c.xyz", "0 0\n1 0 3\n"))


def test_missing_file_and_bad_spec(tmp_path):
    with pytest.raises(GeometryError, match="no such file|not a file"):
        load_airfoil(str(tmp_path / "nope.dat"))
    with pytest.raises(GeometryError, match="naca:"):
        load_airfoil("naca:99")


DATA = Path(__file__).parent / "data"


@pytest.mark.parametrize(
    ("name", "first_ignored", "thickness"),
    [("selig-credit-url.dat", 64, 0.12), ("selig-note.dat", 63, 0.12), ("lednicer-note.dat", 48, 0.15)],
)
def test_trailing_text_after_coordinates_is_ignored_with_a_warning(name, first_ignored, thickness):
    with pytest.warns(AeroOptWarning, match=rf"{name}:{first_ignored}: ignored \d+ lines? of text"):
        foil = read_dat(DATA / name)
    assert foil.max_thickness() == pytest.approx(thickness, abs=2e-3)
    assert len(foil.coords) in (41, 61)


@pytest.mark.filterwarnings("ignore::aero_opt.errors.AeroOptWarning")
def test_text_inside_the_coordinate_block_is_still_an_error(tmp_path):
    lines = (DATA / "selig-credit-url.dat").read_text().splitlines()
    lines[20] = "Profili-> 0.5"
    with pytest.raises(GeometryError, match=r"bad\.dat:21: expected two numbers"):
        read_dat(_write(tmp_path, "bad.dat", "\n".join(lines)))


def test_cli_reads_a_file_with_a_trailer_and_prints_one_warning_line(tmp_path, capsys):
    from aero_opt.cli.main import main

    assert main(["airfoil", str(DATA / "selig-note.dat"), "--out", str(tmp_path / "a.dat")]) == 0
    err = capsys.readouterr().err
    assert "aero-opt: warning:" in err and "selig-note.dat:63" in err
