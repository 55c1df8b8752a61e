"""The README's commands and numbers are the repo's: checked here."""

import contextlib
import io
import pathlib
import re

from .test_benchmarks import load

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def block(marker: str) -> str:
    match = re.search(rf"<!-- {marker} -->\s*```[a-z]*\n(.*?)```", README, re.S)
    assert match, f"README has no block under <!-- {marker} -->"
    return match.group(1)


def test_commands_are_single_lines_with_installs():
    main, tests = block("main-command").strip(), block("test-command").strip()
    assert "\n" not in main and "\n" not in tests
    assert "pip install -e ." in main and "benchmarks/transition_learning.py" in main
    assert tests.index("torch==2.13.0") < tests.index('pip install -e ".[dev,rl]"')
    assert tests.endswith("python -m pytest")
    ci = (ROOT / ".ci" / "run").read_text()
    assert "test-command" in ci  # CI runs the command it extracts from the README


def test_api_tour_runs(capsys):
    exec(compile(block("api-tour"), "README api tour", "exec"), {})
    assert capsys.readouterr().out.startswith("5 subgoals")


def test_transition_matrix_in_readme_is_what_the_main_job_prints(tmp_path):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        load("transition_learning").main(["--out", str(tmp_path)])
    assert block("transition-matrix").strip() in buf.getvalue()
    assert "row 3 back to subgoal 2: 0.257" in buf.getvalue()
    direct = io.StringIO()
    with contextlib.redirect_stdout(direct):
        load("transition_learning").main(["--out", str(tmp_path), "--direct"])
    assert "row 3 back to subgoal 2: 0.265" in direct.getvalue()
