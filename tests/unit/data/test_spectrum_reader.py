"""Reading spectrum files: units, metadata, weights, and one-line errors with locations."""

from __future__ import annotations

import numpy as np
import pytest

import clutchfit as cf
from clutchfit.errors import InputError

GOOD = """# clutch: test
# torque_at: input
frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,loss_stiffness_nm_per_deg
10,1,20,2
20,1,21,-1.5
10,0.5,20,3
"""


def write(tmp_path, text, name="s.csv"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_reads_units_and_metadata(tmp_path):
    s = cf.read_data(write(tmp_path, GOOD))
    np.testing.assert_allclose(s.omega, 2 * np.pi * np.array([10, 20, 10]))
    np.testing.assert_allclose(s.amplitude, np.radians([1, 1, 0.5]))
    np.testing.assert_allclose(s.storage, np.array([20, 21, 20]) * 180 / np.pi)
    np.testing.assert_allclose(s.loss, np.array([2, -1.5, 3]) * 180 / np.pi)  # signed is valid
    assert s.metadata["clutch"] == "test" and s.torque_at == "input"
    assert len(s.sha256) == 64


def test_si_columns_and_energy_forms_agree(tmp_path):
    th = np.radians(1.0)
    kpp = 2 * 180 / np.pi
    si = write(
        tmp_path,
        "frequency_hz,amplitude_rad,storage_stiffness_nm_per_rad,"
        f"energy_per_cycle_nm_rad\n10,{th},{20 * 180 / np.pi},"
        f"{np.pi * kpp * th**2}\n",
        "si.csv",
    )
    psi = write(
        tmp_path,
        "frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,"
        f"energy_per_amplitude_nm\n10,1,20,{np.pi * kpp * th}\n",
        "psi.csv",
    )
    a, b = cf.read_data(si), cf.read_data(psi)
    for s in (a, b):
        assert s.loss[0] == pytest.approx(kpp, rel=1e-12)
        assert s.storage[0] == pytest.approx(20 * 180 / np.pi, rel=1e-12)


def test_std_columns_become_weights(tmp_path):
    text = (
        "frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,storage_stiffness_nm_per_deg_std,"
        "loss_factor,loss_factor_std\n10,1,20,0.2,0.1,0.01\n"
    )
    s = cf.read_data(write(tmp_path, text))
    assert s.storage_std[0] == pytest.approx(0.2 * 180 / np.pi)
    assert s.loss_kind == "eta" and s.loss_std[0] == pytest.approx(0.01)


BAD = [
    (
        "frequency_hz,amplitude_deg,loss_stiffness_nm_per_deg\n1,1,1\n",
        "column 'storage_stiffness_nm_per_deg'",
    ),
    (
        "frequency_hz,amplitude_deg,storage_stifness_nm_per_deg,loss_factor\n1,1,1,1\n",
        "misspelling",
    ),
    ("frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg\n1,1,1\n", "loss"),
    (
        "frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,loss_factor\n1,1,x,1\n",
        "row 1, column 'storage_stiffness_nm_per_deg': value 'x' is not a number (line 2)",
    ),
    (
        "frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,loss_factor\n1,1,1,1\n2,1,nan,1\n",
        "row 2, column 'storage_stiffness_nm_per_deg'",
    ),
    (
        "frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,loss_factor\n1,1,inf,1\n",
        "is not finite",
    ),
    (
        "frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,loss_factor\n0,1,1,1\n",
        "row 1, column 'frequency_hz': frequency must be > 0",
    ),
    (
        "frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,loss_factor\n1,-1,1,1\n",
        "row 1, column 'amplitude_deg': amplitude must be > 0",
    ),
    (
        "frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,loss_factor\n1,1,1,1\n2,1,1,1\n1,1,2,2\n",
        "row 3, column 'frequency_hz': duplicated point (same frequency and amplitude as row 1)",
    ),
    (
        "frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,loss_factor\n1,1,1\n",
        "row 1: has 3 fields, the header has 4",
    ),
    (
        "frequency_hz,amplitude_deg,amplitude_rad,storage_stiffness_nm_per_deg,loss_factor\n"
        "1,1,0.017,1,1\n",
        "amplitude is given twice",
    ),
    (
        "# torque_at: middle\nfrequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,loss_factor\n"
        "1,1,1,1\n",
        "torque_at must be one of output, input",
    ),
    ("frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,loss_factor\n", "no data rows"),
    ("", "no header and no data rows"),
]


@pytest.mark.parametrize("text, message", BAD)
def test_bad_files_name_file_row_and_column(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(InputError) as err:
        cf.read_data(path)
    msg = str(err.value)
    assert msg.startswith(str(path)) and message in msg and "\n" not in msg


def test_binary_and_missing_files(tmp_path):
    b = tmp_path / "b.csv"
    b.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00")
    with pytest.raises(InputError, match="binary file"):
        cf.read_data(b)
    with pytest.raises(InputError, match="no such file"):
        cf.read_data(tmp_path / "none.csv")
    with pytest.raises(InputError, match="is a folder"):
        cf.read_data(tmp_path)
