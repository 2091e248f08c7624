"""What the Python tests share: where things are, free ports, client configs."""

import json
import os
import pathlib
import signal
import socket
import subprocess
import sys
import threading
import time

import zenoh

ROOT = pathlib.Path(__file__).resolve().parents[2]
BRACO = os.environ.get("BRACO_BIN", str(ROOT / "target" / "debug" / "braco"))
EXAMPLES = ROOT / "examples" / "python"
sys.path.insert(0, str(ROOT / "msgs" / "python"))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def client_config(endpoint):
    """A zenoh config that connects to `endpoint` only (no multicast)."""
    conf = zenoh.Config()
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    return conf


def run_example(name, *args, timeout=60):
    """Runs examples/python/NAME with `args`, as a student would: the finished process and
    the JSON objects it printed, one per line."""
    r = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], capture_output=True, text=True, timeout=timeout)
    return r, [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]


def wait_for_subscriber(publisher, what, timeout=30.0):
    """Waits until a subscriber matches `publisher` (Zenoh's matching status): what it puts
    before then is dropped. `what` names the subscriber in the failure."""
    heard = threading.Event()
    listener = publisher.declare_matching_listener(lambda status: status.matching and heard.set())
    try:
        if publisher.matching_status.matching:
            heard.set()
        assert heard.wait(timeout), f"nothing subscribed to {publisher.key_expr} within {timeout:.0f} s ({what})"
    finally:
        listener.undeclare()


def first_message(session, key, timeout=30.0):
    """The first sample on `key` from now on."""
    got, came = [], threading.Event()
    sub = session.declare_subscriber(key, lambda s: (got.append(s), came.set()))
    try:
        assert came.wait(timeout), f"no message on {key} within {timeout:.0f} s"
        return got[0]
    finally:
        sub.undeclare()


class Process:
    """A process a test started, in its own process group, ended whatever happens.

    `wait_for(text)` reads its output until a line contains `text` (or the ceiling passes,
    and the failure says which line never came); `stop()` asks it to stop with SIGINT, then
    escalates to SIGTERM and SIGKILL of the whole group, each after a generous wait, and
    says if it had to. Use it as a context manager, or call `stop()` in a fixture's teardown.
    """

    def __init__(self, args, env=None, cwd=None, name=None):
        self.name = name or pathlib.Path(str(args[0])).name
        self.lines = []
        self._eof = False
        self._new = threading.Condition()
        self.proc = subprocess.Popen([str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                     env=env, cwd=cwd, start_new_session=True)
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            with self._new:
                self.lines.append(line)
                self._new.notify_all()
        with self._new:
            self._eof = True
            self._new.notify_all()

    @property
    def output(self):
        return "".join(self.lines)

    def wait_for(self, text, timeout=120.0, start=0):
        """The first line from index `start` on that contains `text`."""
        deadline = time.monotonic() + timeout
        with self._new:
            while True:
                for line in self.lines[start:]:
                    if text in line:
                        return line
                if self._eof:
                    self.proc.wait()
                    raise AssertionError(f"{self.name} exited ({self.proc.returncode}) before printing {text!r}:\n{self.output}")
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(f"{self.name} did not print {text!r} within {timeout:.0f} s:\n{self.output}")
                self._new.wait(min(left, 0.5))

    def stop(self, grace=30.0):
        """Ends the process group: SIGINT, then SIGTERM, then SIGKILL. Returns the exit code."""
        if self.proc.poll() is None:
            for sig, wait in ((signal.SIGINT, grace), (signal.SIGTERM, 10.0), (signal.SIGKILL, 10.0)):
                try:
                    if sig == signal.SIGINT:
                        self.proc.send_signal(sig)  # the process itself: it ends its children
                    else:
                        os.killpg(self.proc.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    self.proc.wait(timeout=wait)
                    break
                except subprocess.TimeoutExpired:
                    print(f"{self.name} did not stop within {wait:.0f} s of {sig.name}; escalating", file=sys.stderr)
        # Whatever else is left in its group (a viewer it spawned) goes too.
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        return self.proc.returncode

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        return False


def build_student_crate(folder):
    """`cargo build` of a student's Rust node in `folder`, in braco's own target folder (its
    compiled dependencies are reused where their features match; the first build still
    compiles a few minutes' worth): the path of the program built."""
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR") or pathlib.Path(BRACO).resolve().parents[1])
    build = subprocess.run(["cargo", "build", "--manifest-path", str(pathlib.Path(folder) / "Cargo.toml")], capture_output=True, text=True,
                           timeout=2400, env=dict(os.environ, CARGO_TARGET_DIR=str(target)))
    assert build.returncode == 0, build.stderr[-4000:]
    return target / "debug" / pathlib.Path(folder).name
