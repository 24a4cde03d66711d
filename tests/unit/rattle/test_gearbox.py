"""The documented gearbox parameter set and its overrides."""

from __future__ import annotations

import json
import math

import pytest

from clutchfit.errors import InputError, OptionError
from clutchfit.rattle import Gearbox
from clutchfit.rattle.gearbox import mean_drag
from clutchfit.rattle.run import Harmonic, default_step


def test_every_value_has_a_unit_and_a_reason():
    rows = Gearbox().describe()
    assert len(rows) >= 19
    for name, _value, unit, why in rows:
        assert unit and len(why) > 20, name


def test_overrides_from_a_file_and_assignments(tmp_path):
    f = tmp_path / "gb.json"
    f.write_text(json.dumps({"_comment": "a heavier flywheel", "J1": 0.5, "cylinders": 6}))
    gb = Gearbox.from_json(f)
    assert gb.J1 == 0.5 and gb.cylinders == 6 and gb.J2 == Gearbox().J2
    assert gb.updated({"drag4": "0.05"}).drag4 == 0.05
    with pytest.raises(OptionError, match="did you mean 'drag4'"):
        gb.updated({"drag5": 1})
    with pytest.raises(OptionError, match="positive integer"):
        gb.updated({"cylinders": 2.5})
    f.write_text("[1, 2]")
    with pytest.raises(InputError, match="JSON object"):
        Gearbox.from_json(f)


def test_mean_drag_balances_the_gear_drags_referred_to_the_input_shaft():
    gb = Gearbox()
    w = 750 * 2 * math.pi / 60
    ratio = gb.r3 / gb.r4
    expected = gb.drag3 + gb.cdrag3 * w + ratio * (gb.drag4 + gb.cdrag4 * w * ratio)
    assert mean_drag(gb, w) == pytest.approx(expected, rel=1e-14)


def test_default_step_resolves_the_mesh_mode():
    gb = Gearbox()
    meq = 1 / (gb.r3**2 / gb.J3 + gb.r4**2 / gb.J4)
    period = 2 * math.pi / math.sqrt(gb.k_mesh / meq)
    assert default_step(gb) == pytest.approx(period / 30, rel=1e-12)


def test_harmonic_parsing():
    h = Harmonic.parse("2:300:90")
    assert (h.order, h.amplitude) == (2.0, 300.0) and h.phase == pytest.approx(math.pi / 2)
    for bad in ("2", "0:300", "a:b", "1:2:3:4"):
        with pytest.raises(OptionError):
            Harmonic.parse(bad)
