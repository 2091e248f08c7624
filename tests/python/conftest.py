"""What the Python tests share as fixtures: a `braco launch` on a loopback port of its own,
ready before the first test runs, and ended whatever happens.

`launched(*args)` is the one way a test starts a launch: `braco launch ARGS --listen
tcp/127.0.0.1:PORT --no-multicast`, waited for until it prints its ready line ("Ctrl-C
stops."), stopped at the end of the `with`. `demo` is the default launch (the paper's arm)
for a whole module; `demo_flags` the flags a script connects to it with.
"""

import contextlib
import pathlib
import shutil

import pytest

from _common import BRACO, Process, free_port

try:
    from playwright.sync_api import sync_playwright
except ImportError:  # reported by the skip below
    sync_playwright = None

READY = "Ctrl-C stops."

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
# The marks of a module that drives the page in Chromium (`pytestmark = BROWSER_TESTS`).
BROWSER_TESTS = [
    pytest.mark.skipif(sync_playwright is None, reason="Playwright for Python is not installed (pip install playwright; tests/run.sh does)"),
    pytest.mark.skipif(not pathlib.Path(CHROMIUM).exists(), reason="Debian's chromium is not installed (apt-get install chromium; tests/run.sh does as root)"),
]
# Headless, software-rendered (no GPU), and nothing that reaches for Google's servers.
CHROMIUM_ARGS = ["--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"]


@contextlib.contextmanager
def launched(*args, ready=READY, name="braco launch", env=None, cwd=None):
    """`braco launch ARGS` on a free loopback port, no multicast: yields (endpoint, process)
    once it printed `ready` (None: at once, the caller waits for what it needs)."""
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    with Process([BRACO, "launch", *args, "--listen", endpoint, "--no-multicast"], name=name, env=env, cwd=cwd) as launch:
        if ready is not None:
            launch.wait_for(ready)
        yield endpoint, launch


def flags(endpoint):
    """What a script or a braco command connects to `endpoint` with."""
    return ["--connect", endpoint, "--no-multicast"]


@pytest.fixture(scope="module")
def demo():
    """The default launch (arm_model, its controllers, the kinematics node) for one module:
    (endpoint, process)."""
    with launched() as running:
        yield running


@pytest.fixture(scope="module")
def demo_flags(demo):
    """The flags that connect a script to the module's `demo`."""
    return flags(demo[0])


@pytest.fixture(scope="module")
def browser():
    """Debian's Chromium, headless, driven by Playwright, for one module."""
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()
