"""Studies and the calibration from Python: a study redrawn from the committed records with
its progress events, bad options, and a small calibration that finds a known modulus."""

import json
from pathlib import Path

import pytest

import ceramdem

ROOT = Path(__file__).resolve().parents[3]


def test_fig11_full_redraws_from_the_committed_records(tmp_path):
    events = []
    got = ceramdem.run_study("fig11", scale="full", jobs=2, out=tmp_path, root=ROOT, progress=events.append)
    finished = [e for e in events if e["kind"] == "run_finished"]
    folder = next((ROOT / "studies/results").glob("pore-ucs-full-09cf480e5e6a3177"))
    loaded = {r.id: r for r in ceramdem.records.load(folder)}
    assert len(finished) == finished[0]["total"] == 305
    ids = {e["id"] for e in finished}
    assert ids <= set(loaded)  # every run of the study is a committed record...
    assert all(e["reused"] and e["ok"] for e in finished)  # ...read, not computed
    # ...and the 305 records load with the UCS the records hold, also as a DataFrame.
    frame = ceramdem.records.to_frame([loaded[i] for i in sorted(ids)])
    assert len(frame) == 305
    assert frame["ucs"].tolist() == [loaded[i].run["ucs"] for i in sorted(ids)]
    assert any(str(f).endswith(".png") for f in got["files"]) and got["tables"]
    assert all(Path(f).exists() for f in got["files"])


def test_bad_study_options_name_the_option(tmp_path):
    for kwargs, option in [
        (dict(scale="huge"), "scale"),
        (dict(jobs=0), "jobs"),
        (dict(seeds=0), "seeds"),
        (dict(root=tmp_path), "root"),
    ]:
        with pytest.raises(ValueError, match=option):
            ceramdem.run_study("fig11", out=tmp_path, **({"root": ROOT} | kwargs))
    with pytest.raises(ValueError, match="study"):
        ceramdem.run_study("no-such-study", root=ROOT, out=tmp_path)


def test_a_small_calibration_finds_a_modulus(tmp_path):
    # One target, one free variable: a Young's modulus inside the moduli's range, which the
    # search must reach within the 5 % tolerance it is given.
    target = 520.0
    targets = json.loads((ROOT / "studies/targets/table1.json").read_text())
    targets.update(
        name="e-only",
        targets={"E_GPa": {"value": target, "rel_tol": 0.05}},
        free=[f for f in targets["free"] if f["name"] == "moduli"],
        budget=6,
        scales={"quick": {"resolution": 4.0, "seeds": [1]}},
    )
    path = tmp_path / "e-only.json"
    path.write_text(json.dumps(targets))
    seen = []
    done = ceramdem.calibrate(path, out=tmp_path, root=ROOT, jobs=2, progress=seen.append)
    assert done["status"] == "Converged", done
    best = done["evaluations"][done["best"]]
    assert best["measured"]["E_GPa"] / 1e9 == pytest.approx(target, rel=0.05)
    assert isinstance(done["material"], ceramdem.Material)
    assert [e["index"] for e in seen if e["kind"] == "evaluation"] == list(range(len(done["evaluations"])))
    assert Path(done["dir"], "material.json").exists()
