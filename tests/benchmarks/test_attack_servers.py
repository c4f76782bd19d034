"""Issue 36: benchmarks/attack_servers.py replays its attacks on serve-naoqi, and every one holds. (Its web cases
start serve-web five times, ~30 s: each is tested in this process by tests/web/test_web_trust.py instead.)"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("qi", reason="the [nao] extra is not installed")

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow  # serve-naoqi started twice (~10 s); still run by make test
def test_every_attack_on_the_simulated_nao_holds(tmp_path):
    rows = tmp_path / "rows.json"
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "attack_servers.py"), "--only", "naoqi", "--json",
                        str(rows)],
                       capture_output=True, text=True, timeout=240, cwd=ROOT)  # fmt: skip
    table = json.loads(rows.read_text())
    assert {"1e6 s keyframe", "target past a limit", "getAngles during a motion", "killAll"} <= {
        row["case"] for row in table
    }
    assert r.returncode == 0 and all(row["holds"] for row in table), r.stdout[-3000:]
