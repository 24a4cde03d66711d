"""The reference fits in fits/ are current: regenerating them gives the same results."""

from __future__ import annotations

import hashlib
import importlib.util
import json

import pytest

import clutchfit as cf

from ..helpers import ROOT

spec = importlib.util.spec_from_file_location("regenerate", ROOT / "fits" / "regenerate.py")
regenerate = importlib.util.module_from_spec(spec)
spec.loader.exec_module(regenerate)


@pytest.mark.parametrize("out, args", regenerate.JOBS, ids=[j[0] for j in regenerate.JOBS])
def test_reference_fit_is_current(out, args, run_cli, tmp_path, monkeypatch):
    shipped = json.loads((ROOT / out).read_text(encoding="utf-8"))
    data_path = ROOT / args[1]
    assert shipped["data"]["sha256"] == hashlib.sha256(data_path.read_bytes()).hexdigest(), (
        f"{args[1]} changed since {out} was made: run python fits/regenerate.py"
    )
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv("SOURCE_DATE_EPOCH", regenerate.EPOCH)
    fresh = tmp_path / "fresh.json"
    r = run_cli(*args, "-o", fresh, "--quiet")
    assert r.status == 0, r
    new = json.loads(fresh.read_text(encoding="utf-8"))
    assert new["success"] and shipped["success"]
    assert new["options"] == shipped["options"] and new["model"] == shipped["model"]
    for name, p in shipped["parameters"].items():
        assert new["parameters"][name]["value"] == pytest.approx(p["value"], rel=1e-6), name
    assert cf.load_fit(ROOT / out).params.keys() == cf.load_fit(fresh).params.keys()


def test_import_does_not_need_matplotlib():
    import subprocess
    import sys

    code = "import clutchfit, sys; assert 'matplotlib' not in sys.modules"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
