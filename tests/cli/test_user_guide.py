"""The user guide's commands and code blocks run as written."""

import pathlib
import re
import shlex
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
GUIDE = (ROOT / "docs" / "user_guide.md").read_text()


def _commands():
    return [ln.strip() for block in re.findall(r"```bash\n(.*?)```", GUIDE, flags=re.S)
            for ln in block.splitlines() if ln.strip().startswith("mvds ")]


@pytest.mark.parametrize("cmd", _commands())
def test_guide_command(cmd, tmp_path):
    exe = pathlib.Path(sys.executable).with_name("mvds")
    args = [str(tmp_path / a) if a.endswith("/") else a for a in shlex.split(cmd)[1:]]
    res = subprocess.run([str(exe), *args], capture_output=True, text=True, cwd=ROOT,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr


def test_guide_python_blocks_run_in_sequence():
    code = "\n".join(re.findall(r"```python\n(.*?)```", GUIDE, flags=re.S))
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "alpha_c =" in res.stdout
