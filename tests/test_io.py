"""Results files: atomic writes, partial curves, VTK that parses as XML."""

import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from drysusp import io


def test_curve_round_trip(tmp_path):
    writer = io.CurveWriter(tmp_path / "curve.csv")
    rows = np.arange(2 * len(io.CURVE_COLUMNS), dtype=float).reshape(2, -1) * 0.1
    writer.append(rows)
    writer.close()
    curve = io.read_curve(tmp_path / "curve.csv")
    for i, (name, _) in enumerate(io.CURVE_COLUMNS):
        np.testing.assert_array_equal(curve[name], rows[:, i])


def test_a_curve_of_an_older_version_reads_with_nan_for_the_new_columns(tmp_path):
    old = io.CURVE_HEADER[:11]
    (tmp_path / "curve.csv").write_text(",".join(old) + "\n" + ",".join(["1.5"] * 11) + "\n")
    curve = io.read_curve(tmp_path / "curve.csv")
    assert curve["real_time"].tolist() == [1.5]
    assert np.isnan(curve["notch_depth"]).all() and len(curve["notch_depth"]) == 1
    (tmp_path / "curve.csv").write_text(",".join(old[:10]) + "\n")
    with pytest.raises(io.ResultsError, match="not a drysusp curve"):
        io.read_curve(tmp_path / "curve.csv")


def test_curve_header_names_units(tmp_path):
    io.CurveWriter(tmp_path / "curve.csv").close()
    header = (tmp_path / "curve.csv").read_text().splitlines()[0]
    assert header.startswith("pressure [Pa],water_loss [kg/m^2]")


def test_a_curve_cut_mid_line_keeps_the_complete_rows(tmp_path):
    writer = io.CurveWriter(tmp_path / "curve.csv")
    writer.append(np.ones((3, len(io.CURVE_COLUMNS))))
    writer.close()
    with open(tmp_path / "curve.csv", "a") as f:
        f.write("1.0,2.0")  # killed while writing
    assert len(io.read_curve(tmp_path / "curve.csv")["pressure"]) == 3


def test_a_corrupt_curve_is_rejected(tmp_path):
    (tmp_path / "curve.csv").write_text("not,a,curve\n1,2,3\n")
    with pytest.raises(io.ResultsError, match="not a drysusp curve"):
        io.read_curve(tmp_path / "curve.csv")
    header = ",".join(io.CURVE_HEADER)
    (tmp_path / "curve.csv").write_text(f"{header}\n1,2\n3,4,5,6,7,8,9\n")
    with pytest.raises(io.ResultsError, match="line 2 is corrupt"):
        io.read_curve(tmp_path / "curve.csv")


def test_atomic_json_leaves_no_temporary_file(tmp_path):
    io.write_json(tmp_path / "m.json", {"a": np.float64(1.5), "b": np.arange(3)})
    assert sorted(os.listdir(tmp_path)) == ["m.json"]
    assert (tmp_path / "m.json").read_text().count("1.5") == 1


def test_failed_write_leaves_nothing(tmp_path):
    with pytest.raises(TypeError):
        io.write_json(tmp_path / "m.json", {"a": object()})
    assert os.listdir(tmp_path) == []


def test_unwritable_directory_is_an_os_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OSError, match="out: cannot write the results directory"):
        io.check_writable_directory(blocker / "sub")


def test_vtp_particles_parse_with_expected_arrays():
    xml = io.vtp_particles(
        np.array([[1.0, 2.0], [3.0, 4.0]]), np.array([0.5, 0.25]), np.ones((2, 2))
    )
    root = ET.fromstring(xml)
    piece = root.find("PolyData/Piece")
    assert piece.get("NumberOfPoints") == "2"
    names = {a.get("Name"): a for a in piece.iter("DataArray")}
    assert {"Points", "radius", "force", "connectivity", "offsets"} <= set(names)
    assert [float(v) for v in names["radius"].text.split()] == [0.5, 0.25]
    assert len(names["Points"].text.split()) == 6


def test_vtp_polyline_and_pvd_parse():
    root = ET.fromstring(io.vtp_polylines([np.zeros((3, 2)), np.ones((2, 2))]))
    piece = root.find("PolyData/Piece")
    assert piece.get("NumberOfLines") == "2"
    offsets = [a for a in piece.iter("DataArray") if a.get("Name") == "offsets"][0]
    assert offsets.text.split() == ["3", "5"]
    pvd = ET.fromstring(io.pvd_collection([(0.0, "vtk/a.vtp"), (4000.0, "vtk/b.vtp")]))
    assert [d.get("file") for d in pvd.iter("DataSet")] == ["vtk/a.vtp", "vtk/b.vtp"]
