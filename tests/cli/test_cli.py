import json

import numpy as np
import pytest

from aero_opt.airfoils import naca, read_dat
from aero_opt.cli.main import main


def test_airfoil_writes_dat_and_png(tmp_path, capsys):
    out = tmp_path / "foil.dat"
    assert main(["airfoil", "naca:2412", "--points", "100", "--spacing", "uniform", "--out", str(out)]) == 0
    foil = read_dat(out)
    assert foil.n_points == 100 and foil.is_closed
    assert out.with_suffix(".png").stat().st_size > 0
    assert "max thickness 0.1200" in capsys.readouterr().out


def test_airfoil_from_uiuc_and_point_cloud(tmp_path):
    assert main(["airfoil", "uiuc:clarky", "--out", str(tmp_path / "c.dat")]) == 0
    pts = naca("4412", 120).coords[:-1]
    np.savetxt(tmp_path / "cloud.xyz", pts[np.random.default_rng(0).permutation(len(pts))])
    assert main(["airfoil", str(tmp_path / "cloud.xyz"), "--points", "80", "--out", str(tmp_path / "p.dat")]) == 0
    assert read_dat(tmp_path / "p.dat").max_thickness() == pytest.approx(0.12, abs=3e-3)


@pytest.mark.parametrize(("name", "text", "line"), [
    ("bad.dat", "NAME\n1 0\n0.5 0.1\n#c\nx y z\n0 0\n", 5),  # text inside the coordinate block
    ("bad.xyz", "1 0\n0.5 0.1\n0.2 inf\n", 3),
    ("bad.csv", "x,y\n1,0\n0.5,0.1,7\n", 3),
])  # fmt: skip
def test_malformed_input_exits_2_naming_file_and_line(tmp_path, capsys, name, text, line):
    path = tmp_path / name
    path.write_text(text)
    out = tmp_path / "out.dat"
    assert main(["airfoil", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:{line}:" in err and err.count("\n") == 1
    assert not out.exists()


def test_bad_points_and_unknown_names(tmp_path, capsys):
    assert main(["airfoil", "naca:0012", "--points", "3", "--out", str(tmp_path / "a.dat")]) == 2
    assert "--points >= 10 (got 3)" in capsys.readouterr().err
    assert main(["airfoil", "uiuc:nosuchfoil", "--out", str(tmp_path / "a.dat")]) == 2
    with pytest.raises(SystemExit) as exc:
        main(["template", "nope", "--out", str(tmp_path)])
    assert exc.value.code == 2


def test_airfoils_lists_uiuc(capsys):
    assert main(["airfoils", "--contains", "clark"]) == 0
    assert "uiuc:clarky" in capsys.readouterr().out.split()


def test_template_and_check_mesh(tmp_path, capsys):
    out = tmp_path / "tri"
    assert main(["template", "tri-coarse", "--out", str(out)]) == 0
    for name in ("mesh.npz", "mesh.vtu", "mesh.su2", "mesh.msh", "surface.dat", "mesh.png", "quality.json"):
        assert (out / name).exists(), name
    capsys.readouterr()
    assert main(["check-mesh", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["aero_opt"]
    assert d["E1"] == d["E2"] == d["E3"] == d["E4"] == 0 and d["ok"]
    assert main(["check-mesh", str(tmp_path / "missing")]) == 2


def test_check_mesh_openfoam(openfoam, tmp_path, capsys):
    out = tmp_path / "hyb"
    assert main(["template", "hybrid", "--out", str(out), "--openfoam"]) == 0
    assert "Mesh OK" in capsys.readouterr().out
    assert main(["check-mesh", str(out), "--openfoam", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["checkMesh"]["mesh_ok"] and res["checkMesh"]["Q4"] == res["aero_opt"]["Q4"]


def test_train_snapshot_without_a_checkpoint_exits_2(tmp_path, capsys):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text("template: tri-coarse\nlatent_dim: 8\nhidden: 8\nn_train: 10\nn_test: 2\nn_points: 100\nepochs: 1\n")
    assert main(["train", str(cfg), "--out", str(tmp_path / "run"), "--snapshot", str(tmp_path / "s.pt")]) == 2
    assert "no training checkpoint" in capsys.readouterr().err
    assert not (tmp_path / "s.pt").exists()
