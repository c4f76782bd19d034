"""NaoDrawLine-v1: the retimed CPG, chord deviations, the straightening refinement, v1 maps (issue 13)."""

from helpers import cpgdraw


def test_learn_straight_cli_tiny(tmp_path):
    r = cpgdraw(
        "learn", "--method", "straight", "--samples", "2", "--lengths", "15", "--max-trials", "6",
        "--quiet", "--out", str(tmp_path / "s"),
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    import json

    doc = json.loads((tmp_path / "s" / "map.json").read_text())
    assert doc["env_id"] == "NaoDrawLine-v1" and len(doc["alphas"][0][0][0]) == 4
    record = json.loads((tmp_path / "s" / "learning.json").read_text())["records"][1]
    assert len(record["final_straightness_mm"]) == 8
