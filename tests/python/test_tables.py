"""The CSV tables of `sweep` and `tradeoff` read into pandas with no post-processing: one numeric column per
input and output, units in the column names, and the numbers the module computes."""
import subprocess

import numpy as np
import pandas as pd

import screwprop
from conftest import CLI, DESIGN, PAPER


def test_sweep_csv_reads_into_pandas_as_numbers(tmp_path, paper):
    subprocess.run([CLI, "sweep", PAPER, "--substrate", "snow", "--x", "drive.ballast_diameter=24mm:144mm:7",
                    "--y", "drive.blade_height=4.5mm:27mm:5", "--out", str(tmp_path)], check=True, capture_output=True)
    df = pd.read_csv(tmp_path / "snow.csv")
    for column in ["drive.ballast_diameter_m", "drive.blade_height_m", "x_factor", "y_factor", "max_payload_kg",
                   "utilization_at_max"]:
        assert pd.api.types.is_float_dtype(df[column]), (column, df[column].dtype)
    assert set(df["status"]) <= set(screwprop.STATUS_NAMES)
    grid = screwprop.payload_grid(paper, "snow", {"drive.ballast_diameter": np.linspace(0.024, 0.144, 7),
                                                  "drive.blade_height": np.linspace(0.0045, 0.027, 5)})
    np.testing.assert_allclose(df["max_payload_kg"].to_numpy(), grid["max_payload_kg"].ravel(), rtol=1e-12)


def test_tradeoff_csv_reads_into_pandas_as_numbers(tmp_path):
    subprocess.run([CLI, "tradeoff", DESIGN, "--substrate", "snow", "--vary", "optimize.motor_torque_max=2:6:4",
                    "--out", str(tmp_path)], check=True, capture_output=True)
    df = pd.read_csv(tmp_path / "tradeoff.csv")
    for column in ["optimize.motor_torque_max_nm", "max_payload_kg", "drive.ballast_diameter_m", "motor_torque_nm",
                   "drive_mass_kg", "iterations"]:
        assert pd.api.types.is_numeric_dtype(df[column]), (column, df[column].dtype)
    assert pd.api.types.is_bool_dtype(df["warm_start"])
    assert (np.diff(df["max_payload_kg"]) >= -1e-7 * df["max_payload_kg"].max()).all()
