"""The README's and the docs pages' commands and numbers are the repo's: checked here."""

import contextlib
import io
import pathlib
import re
import subprocess

import pytest

from .test_benchmarks import load

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
#: The README and every docs page: the quoted blocks and tables live in one of them.
PAGES = {path.relative_to(ROOT).as_posix(): path.read_text()
         for path in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]}
#: The README's length limit (issue 33): what it is, the two commands, the headline.
README_MAX_LINES = 250


def _find(pattern: str, what: str, marker: str) -> re.Match:
    hits = [(name, m) for name, text in PAGES.items()
            if (m := re.search(pattern, text, re.S))]
    assert hits, f"no page has a {what} under <!-- {marker} -->"
    assert len(hits) == 1, f"<!-- {marker} --> is in {[name for name, _ in hits]}"
    return hits[0][1]


def block(marker: str) -> str:
    return _find(rf"<!-- {marker} -->\s*```[a-z]*\n(.*?)```", "block", marker).group(1)


def table(marker: str) -> str:
    return _find(rf"<!-- {marker} -->\n((?:\|[^\n]*\|\n)+)", "table", marker).group(1).strip()


@pytest.mark.slow
def test_main_job_table_is_what_the_main_job_writes(tmp_path):
    """The README's seed-6.3 tables are exactly those the main command produces.

    The first seed set (``--replicate 0``: its 100 runs are the tables'); the pooled
    figures over all five sets are :func:`test_main_job_pooled_figures`'s.
    """
    from bsc_gym.cli import main

    assert main(["bench", "seed-6.3", "--out", str(tmp_path), "--quiet",
                 "--replicate", "0"]) == 0
    report = (tmp_path / "report.md").read_text()
    for marker in ("seed-6.3-table", "seed-6.3-paired", "seed-6.3-plan-table",
                   "seed-6.3-plan-paired", "seed-6.3-practice", "seed-6.3-learning"):
        assert table(marker) in report, marker
    for phrase in ("| cycle time [s] | 8 | 42.87 | 52.81 | 11.16 (-44.62 to 72.97) | 0.2 |",
                   "in 10 % of them (median over novices; range 3-34 %), against 7 % for a "
                   "uniform guess and 27 %", "(median 42.9 s) is 9.3 s hands-off",
                   "and 34.7 s moving",
                   "| cycle time [s] | 8 | 42.82 | 27.27 | -13.42 (-81.57 to -6.95) | 0.0078 |",
                   "0.35 (-0.04 to 0.58) | 0.016 |"):
        assert phrase in report, phrase  # the numbers the README's prose quotes


@pytest.mark.full_job
def test_main_job_pooled_figures(tmp_path):
    """The README's pooled figures over the five seed sets: the main command itself.

    5-10 min on 2 cores (5.4 min at load ~1, 10.4 at load 4-6), so outside the default
    run (``python -m pytest -m full_job``; the first set's tables are checked by every
    run); the stop's checklist runs it.
    """
    from bsc_gym.cli import main

    assert main(["bench", "seed-6.3", "--out", str(tmp_path), "--quiet"]) == 0
    replication = (tmp_path / "replication.md").read_text()
    for phrase in ("11.16, 29.86, 22.08, 37.99, 36.26", "28.33 (95 % CI 20.21 to 36.44)",
                   "Positive control (oracle) pooled: -11.57 (Wilcoxon p 3.2e-06)",
                   "Negative control (random) pooled: -0.11 (p 0.75)",
                   "Learning gate: 0 of 15 models pass"):
        assert phrase in replication, phrase


@pytest.mark.slow
def test_quadrotor_tables_are_what_its_benchmark_writes(tmp_path):
    """The README's quadrotor tables are exactly those of ``bsc-gym bench quadrotor``."""
    from bsc_gym.cli import main

    assert main(["bench", "quadrotor", "--out", str(tmp_path), "--quiet"]) == 0
    report = (tmp_path / "report.md").read_text()
    for marker in ("quadrotor-table", "quadrotor-paired", "quadrotor-acro"):
        assert table(marker) in report, marker
    for phrase in ("18.2 |", "149.4 |", "p = 0.25", "| manual | 20 | 27.30 |", "6 of 20 |"):
        assert phrase in report


@pytest.mark.slow
def test_ur5_table_is_what_its_benchmark_writes(tmp_path):
    """The README's UR5 table is exactly the one ``bsc-gym bench ur5-surface`` writes."""
    from bsc_gym.cli import main

    assert main(["bench", "ur5-surface", "--out", str(tmp_path), "--quiet"]) == 0
    report = (tmp_path / "report.md").read_text()
    assert table("ur5-table") in report and table("ur5-stiffness") in report
    for phrase in ("-76.5 (", "-85.0 ("):
        assert phrase in report


@pytest.mark.slow
def test_abb_table_is_what_its_benchmark_writes(tmp_path):
    """The README's ABB table is exactly the one ``bsc-gym bench abb-inspection`` writes."""
    from bsc_gym.cli import main

    assert main(["bench", "abb-inspection", "--out", str(tmp_path), "--quiet"]) == 0
    report = (tmp_path / "report.md").read_text()
    assert table("abb-table") in report
    for phrase in ("-3.7 (", "-12.0 (", "| 0.016 |"):
        assert phrase in report


def test_commands_are_single_lines_with_installs():
    main, tests = block("main-command").strip(), block("test-command").strip()
    assert "\n" not in main and "\n" not in tests
    assert "pip install -e ." in main and main.endswith("bsc-gym bench seed-6.3 --out "
                                                          "results/seed-6.3")
    assert tests.index("torch==2.13.0") < tests.index('pip install -e ".[dev,rl,dist]"')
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


# ------------------------------------------------------------------ issue 20: every snippet

PYTHON_BLOCKS = re.findall(r"```python\n(.*?)```", README, re.S)


@pytest.mark.parametrize("index", range(len(PYTHON_BLOCKS)))
def test_every_python_snippet_runs_alone(index, tmp_path, monkeypatch):
    """Each ```python block runs by itself, in a fresh namespace (a reader copies one)."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    code = compile(PYTHON_BLOCKS[index], f"README python block {index + 1}", "exec")
    exec(code, {"__name__": f"readme_block_{index + 1}"})


def test_the_readme_has_python_snippets():
    """The README keeps its API tour; the other examples live on the docs pages, run by
    ``tests/test_doctests.py``."""
    assert len(PYTHON_BLOCKS) >= 1


# ------------------------------------------------------------------ issue 33: a short README


def test_readme_is_at_most_250_lines():
    lines = README.count("\n")
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines (at most {README_MAX_LINES})"


def test_the_command_blocks_stay_in_the_readme():
    """CI extracts the test command from README.md itself (``.ci/run``)."""
    for marker in ("main-command", "test-command"):
        assert re.search(rf"<!-- {marker} -->\n```bash\n[^\n]+\n```", README), marker


def _repo_files() -> list[pathlib.Path]:
    """Every tracked file (``git ls-files``), or every file but ``.git`` outside a clone."""
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                             check=True, timeout=60).stdout
        names = [n for n in out.decode().split("\0") if n]
    except (OSError, subprocess.SubprocessError):
        names = []
    if names:
        return [ROOT / n for n in names if (ROOT / n).is_file()]
    return [p for p in ROOT.rglob("*") if p.is_file() and ".git" not in p.relative_to(ROOT).parts]


#: What no file may cite: the workspace's files outside the repository (built from parts so
#: that this file does not mention them itself).
OUTSIDE = re.compile(rb"\.\./" + b"shared" + rb"\b|" + b"SPEC" + rb"(?:\.md| \xc2\xa7)|" + b"FACTS"
                     + rb"\.md")


def test_no_file_cites_a_path_outside_the_repository():
    """The repo is self-contained: the method is docs/method.md, not a file next to it."""
    files = _repo_files()
    assert len(files) > 50
    cited = sorted(p.relative_to(ROOT).as_posix() for p in files
                   if OUTSIDE.search(p.read_bytes()))
    assert cited == [], f"files citing paths outside the repository: {cited}"


def test_the_outside_citation_check_finds_a_citation():
    """The pattern catches each of the three forms (so the test above can fail)."""
    for text in (b"see ../" + b"shared/x", b"the " + b"SPEC" + b".md", b"FACTS" + b".md)",
                 ("(" + "SPEC" + " §2)").encode()):
        assert OUTSIDE.search(text), text
    assert not OUTSIDE.search(b"bsc_gym/shared_control/.." + b"/shared_control docs/method.md")


def test_method_page_has_the_sections_the_code_cites():
    """Every "docs/method.md §N.M" cited in the package exists as a heading of that page."""
    headings = set(re.findall(r"^#{2,3} (\d+(?:\.\d+)?)\.? ", PAGES["docs/method.md"], re.M))
    cited = set()
    for path in [*(ROOT / "bsc_gym").rglob("*.py"), *(ROOT / "tests").rglob("*.py")]:
        for a, b in re.findall(r"method\.md §(\d+(?:\.\d+)?)(?:-(\d+))?", path.read_text()):
            cited.add(a)
            if b:
                cited.add(b)
    assert cited, "nothing cites docs/method.md"
    assert cited <= headings, f"cited but not in docs/method.md: {sorted(cited - headings)}"


def test_readme_tables_rewrites_the_page_that_holds_the_marker(tmp_path, capsys):
    """``benchmarks/readme_tables.py`` finds a marker on a docs page and rewrites it there."""
    page = tmp_path / "quadrotor.md"
    page.write_text(PAGES["docs/tasks/quadrotor.md"])
    fresh = "| condition | n |\n|---|---|\n| manual | 20 |"
    report = tmp_path / "results" / "quadrotor" / "report.md"
    report.parent.mkdir(parents=True)
    report.write_text(f"# Quadrotor\n\n{fresh}\n\n| a |\n|---|\n| 1 |\n")
    tool = load("readme_tables")
    args = [str(tmp_path / "results"), "--page", str(page)]
    assert tool.main([*args, "--check"]) == 1  # the page quotes other numbers
    assert "quadrotor-table" in capsys.readouterr().out
    assert tool.main(args) == 0
    assert f"<!-- quadrotor-table -->\n{fresh}\n" in page.read_text()
    capsys.readouterr()
    tool.main([*args, "--check"])
    assert re.search(r"^quadrotor-table \(.*quadrotor\.md\): same$", capsys.readouterr().out, re.M)


def test_every_quoted_table_marker_is_on_a_page():
    """Each table ``readme_tables.py`` keeps up to date is quoted on exactly one page."""
    tables = load("readme_tables").TABLES
    for marker in tables:
        if marker == "seed-6.3-visit-rules":
            continue  # quoted in prose only; the report carries the table
        assert table(marker).startswith("|"), marker


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def test_links_between_the_pages_resolve():
    """Every relative link of the README and the docs pages names a file (and heading)."""
    broken = []
    for name, text in PAGES.items():
        here = (ROOT / name).parent
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+:", target):
                continue  # http(s), mailto
            path, _, anchor = target.partition("#")
            file = (here / path).resolve() if path else ROOT / name
            if not file.exists():
                broken.append(f"{name}: {target}")
            elif anchor and file.suffix == ".md":
                headings = re.findall(r"^#+ (.+)$", file.read_text(), re.M)
                if anchor not in {_slug(h) for h in headings}:
                    broken.append(f"{name}: {target} (no such heading)")
    assert broken == [], broken
