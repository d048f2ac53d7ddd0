"""The README's Python examples run as printed."""
import re
import textwrap
from pathlib import Path


def test_readme_python_blocks_run(monkeypatch):
    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^( *)```python\n(.*?)^ *```", readme, flags=re.S | re.M)
    assert len(blocks) >= 2
    monkeypatch.chdir(root)
    for _, code in blocks:
        exec(compile(textwrap.dedent(code), "README.md", "exec"), {})
