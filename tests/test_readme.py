"""The README's examples run as printed: its Python blocks run, and every `$ fivebar ...`
example prints exactly the lines under it (stdout and stderr, in order)."""
import re
import shlex
import textwrap
from pathlib import Path

import pytest

from fivebar.runtime import cli
from fivebar.runtime.description import default_description_path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")

#: The robot files the README's examples name, by the comment on their line: what the
#: example says is wrong in them, applied to the embedded description.
ROBOT_FILES = {
    "[Rig] instead of [rig]": lambda text: text.replace("[rig]", "[Rig]"),
    "a13 in mm by mistake": lambda text: text.replace("a13 = { value = 0.125,", "a13 = { value = 125,"),
}


def cli_examples(text: str = README):
    """(command line, comment, expected output lines) of every `$ fivebar` line in a code block."""
    examples = []
    for block in re.findall(r"^```[a-z]*\n(.*?)^```", text, flags=re.S | re.M):
        current = None
        for line in block.splitlines():
            if line.startswith("$ "):
                command, _, comment = line[2:].partition("#")
                current = (command.strip(), comment.strip(), [])
                examples.append(current)
            elif current is not None:
                current[2].append(line)
    return [e for e in examples if e[0].startswith("fivebar ")]


def test_readme_python_blocks_run(monkeypatch):
    blocks = re.findall(r"^( *)```python\n(.*?)^ *```", README, flags=re.S | re.M)
    assert len(blocks) >= 2
    monkeypatch.chdir(ROOT)
    for _, code in blocks:
        exec(compile(textwrap.dedent(code), "README.md", "exec"), {})


def test_the_readme_has_cli_examples():
    commands = [c for c, _, _ in cli_examples()]
    assert "fivebar fk 90 90" in commands and "fivebar ik 39.0625 0" in commands
    assert all(expected for _, _, expected in cli_examples()), "an example without its output"


@pytest.mark.parametrize("command, comment, expected", cli_examples(), ids=lambda v: v if isinstance(v, str) else "")
def test_readme_cli_example_verbatim(command, comment, expected, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("FIVEBAR_QUIET", "1")  # no one-off "compiling the C backend" line
    argv = shlex.split(command)[1:]
    if "mine.toml" in argv:
        assert comment in ROBOT_FILES, f"README example {command!r} # {comment}: add its robot file to ROBOT_FILES"
        text = default_description_path().read_text(encoding="utf-8")
        changed = ROBOT_FILES[comment](text)
        assert changed != text, f"the edit for {comment!r} no longer applies to the embedded description"
        (tmp_path / "mine.toml").write_text(changed, encoding="utf-8")
    cli.main(argv)
    out, err = capsys.readouterr()
    got = (out + err).splitlines()
    assert got == expected, f"README: $ {command}\nexpected:\n" + "\n".join(expected) + "\ngot:\n" + "\n".join(got)



def test_make_help_lists_every_target_the_readme_names():
    import shutil
    import subprocess
    if shutil.which("make") is None:
        pytest.skip("make is not installed")
    named = set(re.findall(r"`make ([a-z][a-z-]*)", README)) | set(re.findall(r"^make ([a-z][a-z-]*)", README, flags=re.M))
    assert {"demo", "test", "bench", "bench-check", "docs", "check-docs"} <= named
    listed = subprocess.run(["make", "-s", "help"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    missing = sorted(t for t in named if not re.search(rf"^make {re.escape(t)}\b", listed, flags=re.M))
    assert not missing, f"make help does not list {missing}"
