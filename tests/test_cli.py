import pathlib
import shutil
import subprocess
import sys

import pytest

import bsc_gym
from bsc_gym.cli import main


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert bsc_gym.__version__ in capsys.readouterr().out


def test_list_prints_both_kinds(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "sim ids" in out and "hardware ids" in out
    for env_id in bsc_gym.registered_ids():
        assert env_id in out


def test_unknown_command_fails(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["frobnicate"])
    assert exc.value.code == 2


def test_console_script_installed():
    beside = pathlib.Path(sys.executable).parent / "bsc-gym"
    exe = str(beside) if beside.exists() else shutil.which("bsc-gym")
    assert exe is not None, "the bsc-gym console script is not on PATH"
    out = subprocess.run([exe, "--version"], capture_output=True, text=True, check=True)
    assert bsc_gym.__version__ in out.stdout
