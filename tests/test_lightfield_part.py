"""``raycheck light_field [FILE]``: the part runner on a file and on the embedded light field."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import skimage.data

from compare.cli import main
from compare.parts.light_field import run
from paraxial.lightfield import save, synthesize


def test_cli_on_a_file(tmp_path, capsys):
    pics = [np.asarray(skimage.data.coffee())[::4, ::4],
            np.asarray(skimage.data.camera())[::4, ::4]]
    lf, _ = synthesize(pics, [-0.0261, -0.0374], n_rays=400_000, rng=3, widths=0.008,
                           max_angle=0.2)
    path = save(tmp_path / "lightField.mat", lf)
    out = tmp_path / "out"
    assert main(["light_field", str(path), "--out", str(out), "--no-progress"]) == 0
    for name in ("focus_curve.png", "found.png", "raw.png", "lightfield.json", "result.json"):
        assert (out / name).stat().st_size > 0
    res = json.loads((out / "lightfield.json").read_text())
    assert [round(f["distance"], 3) for f in res["found"]] == [-0.037, -0.026]
    assert res["truth"] is None                      # a file carries no truth
    result = json.loads((out / "result.json").read_text())
    assert len(result["answers"]) == 4
    assert all(any(ch.isdigit() for ch in a) for _, a in result["answers"])
    marks = re.findall(r"^  \[(PASS|FAIL)\] (\w+): ", capsys.readouterr().out, re.M)
    assert marks == [("PASS", c["name"]) for c in result["checks"]]  # every check, each PASS


def test_cli_refuses_a_bad_file(tmp_path, capsys):
    bad = tmp_path / "bad.mat"
    bad.write_text("not a light field\n")
    assert main(["light_field", str(bad), "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    assert "not a MATLAB" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_cli_nan_rays_refused_or_dropped(tmp_path, capsys):
    lf, _ = synthesize([np.asarray(skimage.data.coffee())[::4, ::4]], [-0.0301],
                       n_rays=200_000, rng=4, widths=0.008, max_angle=0.2)
    b = lf.rays
    x = b.x.copy()
    x[[3, 77, 1234]] = np.nan
    ty = b.theta_y.copy()
    ty[5000] = np.inf
    path = tmp_path / "nan.npz"
    np.savez(path, ray_x=x, ray_y=b.y, ray_theta_x=b.theta_x, ray_theta_y=ty,
             ray_color=b.color)
    assert main(["light_field", str(path), "--out", str(tmp_path / "o1"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "4 of 200000 rays" in err and "--drop-invalid" in err
    out = tmp_path / "o2"
    assert main(["light_field", str(path), "--drop-invalid", "--out", str(out),
                 "--no-progress"]) == 0
    res = json.loads((out / "lightfield.json").read_text())
    assert res["n_dropped"] == 4 and res["n_rays"] == 200_000 - 4
    assert len(res["found"]) == 1 and abs(res["found"][0]["distance"] + 0.0301) < 1e-3


@pytest.mark.slow
def test_embedded_light_field_part(tmp_path):
    """The report's configuration: 7.5 M rays, four pictures ~3 mm apart, truth known.

    Seed 4 is one whose rocket the finder once missed (with 2 M detection rays its peak stood
    only 2σ above the dip toward its neighbour 3 mm away).
    """
    result = run(tmp_path, quick=True, seed=4, progress=False)
    checks = {c.name: c for c in result.checks}
    assert set(checks) == {"pictures_found", "depth_error", "pure_noise",
                           "speed_ratio_projected", "separation_gain"}
    for name in ("pictures_found", "depth_error", "pure_noise"):   # not the timing check
        assert checks[name].passed, (name, checks[name].value)
    truth = [t["distance"] for t in result.metrics["truth"]]
    found = result.metrics["search"]["found"]
    assert len(found) == len(truth)
    for f, t in zip(found, truth, strict=True):      # within a quarter of its own level's DoF
        assert abs(f["distance"] - t) < 0.25 * f["depth_of_field"]
    assert {f.path for f in result.figures} == {"focus_curve.png", "found.png", "raw.png",
                                                "separated.png", "family_recall.png",
                                                "lightfield_resolution.png",
                                                "lightfield_speed.png",
                                                "lightfield_frontier.png"}
    assert (tmp_path / "family_table.json").exists()
    assert checks["separation_gain"].passed, checks["separation_gain"].value
    assert (tmp_path / result.metrics["movie"]).is_file()
