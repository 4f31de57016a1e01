"""A script that starts worker processes without guarding its top level: each spawned worker imports it again
and dies as it starts. The run is a result (status 3), and its message says the likely cause."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SCRIPT = """\
import json
from linkopt.io import load_mechanism, resolve_config
from linkopt.optimize import optimize_design
mech = load_mechanism({path!r})
res = optimize_design(mech, resolve_config(mech, None), workers=2)
print("RESULT " + json.dumps([res.status, res.message, res.iterations]))
"""


def test_an_unguarded_script_gets_a_result_that_names_the_guard(tmp_path):
    script = tmp_path / "unguarded.py"
    script.write_text(SCRIPT.format(path=str(ROOT / "mechanisms" / "five_bar.yaml")))
    out = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    lines = [line for line in out.stdout.splitlines() if line.startswith("RESULT ")]
    assert out.returncode == 0 and len(lines) == 1, (out.stdout[-2000:], out.stderr[-2000:])
    status, message, iterations = json.loads(lines[0].removeprefix("RESULT "))
    assert status == 3 and iterations == 0, message
    assert message.startswith("lost a worker process at iteration 1 (BrokenProcessPool)"), message
    assert 'if __name__ == "__main__":' in message and "workers=1" in message, message
