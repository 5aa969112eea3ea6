"""Shared fixtures: every kernel test runs on every CPU OpenCL device found (PyPI's PoCL, and Debian's PoCL and
Intel's CPU runtime where installed), so the kernels are checked on each compiler. Oclgrind, a simulator, has its
own test. The command line is run as a user would (`run_cli`), and on a mistake (`cli_error`)."""
import os
import re
import subprocess
import sys
from typing import Callable

import pytest

from clshade.cli import main
from clshade.device import list_devices
from clshade.device_choice import choose_device

# the extremes catalogue's tests are made there: their failing asserts show the values as a test file's do
pytest.register_assert_rewrite("tests.extremes")

CPU_DEVICES = [info for info in list_devices() if info.is_cpu and not info.is_simulator]
# opt-in for quick runs (bench/mutants.py): only the device CLSHADE_DEVICE, or else the default rule, picks
if os.environ.get("CLSHADE_TEST_ONE_DEVICE") and CPU_DEVICES:
    chosen = choose_device()
    CPU_DEVICES = [info for info in CPU_DEVICES if info.index == chosen.index]


def short_id(info) -> str:
    version = re.search(r"PoCL [^ ]+", info.platform)
    vendor = re.sub(r"\(R\)|\(TM\)", "", info.platform).split()[0]   # "Intel(R) OpenCL 3.1" -> "Intel"
    return f"{info.index}-{version.group(0).replace(' ', '') if version else vendor}"


@pytest.fixture(params=CPU_DEVICES or [None], ids=[short_id(info) for info in CPU_DEVICES] or ["no-device"])
def device(request):
    if request.param is None:
        pytest.fail("no OpenCL CPU device found: install pocl-binary-distribution")
    return request.param


def _run_cli(*args) -> tuple[int, str, str]:
    done = subprocess.run([sys.executable, "-m", "clshade", *map(str, args)], capture_output=True, text=True,
                          timeout=300)
    return done.returncode, done.stdout, done.stderr


@pytest.fixture
def run_cli() -> Callable[..., tuple[int, str, str]]:
    """Runs `python -m clshade ARGS` as a user would: (exit code, stdout, stderr)."""
    return _run_cli


@pytest.fixture
def cli_error(capsys) -> Callable[..., str]:
    """Runs the command line on a mistake and returns the one line it prints, having asserted what every mistake
    gets: exit code 2, no traceback, and one line on stderr besides `warning:` lines. The CLI runs in this process
    (`clshade.cli.main`), or with as_user=True as `python -m clshade`."""
    def run(*args, as_user: bool = False) -> str:
        if as_user:
            code, _, err = _run_cli(*args)
        else:
            capsys.readouterr()
            try:
                code = main([str(arg) for arg in args])
            except SystemExit as stop:   # argparse's own errors end the parse with sys.exit
                code = stop.code
            err = capsys.readouterr().err
        assert code == 2, f"exit code {code}: {err}"
        assert "Traceback" not in err, err
        lines = [line for line in err.splitlines() if not line.startswith("warning:")]
        assert len(lines) == 1, err
        return lines[0]
    return run
