"""A lab made of Linux network namespaces: hosts on one switch (a bridge), each running braco
processes as a lab PC would. Needs root and iproute2 (`ip netns`); CI runs as root.

`Network` makes the namespaces and removes them whatever happens; `Lab` starts braco
processes in them (as `_common.Process`, so each waits for what it prints and ends its
process group) and runs the example scripts with a user's configuration; `classroom` is
both, with the configurations of `braco classroom init` and the router running.
"""

import contextlib
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import pytest

from _common import BRACO, EXAMPLES, Process


def sh(*cmd, check=True):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {r.stderr}")
    return r


def need_root():
    if os.geteuid() != 0 or shutil.which("ip") is None:
        pytest.fail("the classroom tests need root and iproute2 (`ip netns`); CI runs as root")


class Network:
    """`hosts` ({name: address}) on one switch, each in its namespace `<tag>-<name>`."""

    def __init__(self, tag, hosts):
        self.tag, self.hosts = tag, hosts
        self.switch = f"{tag}-sw"

    def ns(self, host):
        return f"{self.tag}-{host}"

    def run_in(self, host, *cmd):
        return ["ip", "netns", "exec", self.ns(host), *cmd]

    def __enter__(self):
        try:
            sh("ip", "netns", "add", self.switch)
            sh("ip", "netns", "exec", self.switch, "ip", "link", "add", "br0", "type", "bridge")
            sh("ip", "netns", "exec", self.switch, "ip", "link", "set", "br0", "up")
            for i, (host, ip) in enumerate(self.hosts.items()):
                ns, a, b = self.ns(host), f"{self.tag}{i}a", f"{self.tag}{i}b"
                sh("ip", "netns", "add", ns)
                sh("ip", "link", "add", a, "type", "veth", "peer", "name", b)
                sh("ip", "link", "set", a, "netns", ns)
                sh("ip", "link", "set", b, "netns", self.switch)
                sh("ip", "netns", "exec", self.switch, "ip", "link", "set", b, "master", "br0")
                sh("ip", "netns", "exec", self.switch, "ip", "link", "set", b, "up")
                sh("ip", "netns", "exec", ns, "ip", "addr", "add", f"{ip}/24", "dev", a)
                sh("ip", "netns", "exec", ns, "ip", "link", "set", a, "up")
                sh("ip", "netns", "exec", ns, "ip", "link", "set", "lo", "up")
        except BaseException:
            self.__exit__()
            raise
        return self

    def __exit__(self, *exc):
        for host in self.hosts:
            sh("ip", "netns", "del", self.ns(host), check=False)
        sh("ip", "netns", "del", self.switch, check=False)
        return False


class Lab:
    """braco processes on the hosts of `net`, with the configurations in `configs`."""

    def __init__(self, net, configs):
        self.net, self.configs = net, pathlib.Path(configs)
        self.procs = {}

    def start(self, name, host, *args):
        self.procs[name] = Process(self.net.run_in(host, BRACO, *map(str, args)), name=name)
        return self.procs[name]

    def stop(self, name):
        self.procs.pop(name).stop()

    def stop_all(self):
        for name in list(self.procs):
            self.stop(name)

    def script(self, host, user, name, *args, timeout=60, config=None):
        """An example script on `host` with `user`'s configuration (or the file `config`)."""
        config = config or self.configs / f"{user}.json5"
        cmd = self.net.run_in(host, sys.executable, str(EXAMPLES / name), *map(str, args), "--config", str(config))
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)

    def python(self, host, *args, name=None):
        """A Python script in `host`'s namespace, as a `Process`."""
        self.procs[name] = Process(self.net.run_in(host, sys.executable, *map(str, args)), name=name)
        return self.procs[name]

    def braco(self, host, *args):
        return subprocess.run(self.net.run_in(host, BRACO, *map(str, args)), capture_output=True, text=True, timeout=60)

    def joint_states(self, host, user, namespace, count=1):
        """`count` joint_states messages of `namespace`, seen with `user`'s credentials."""
        r = self.script(host, user, "watch_joints.py", "--namespace", namespace, "--count", count, "--json", timeout=60)
        assert r.returncode == 0, r.stdout + r.stderr
        return [json.loads(line)["position"] for line in r.stdout.splitlines() if line.startswith("{")]

    def joints(self, host, user, namespace):
        return self.joint_states(host, user, namespace)[0]

    def joints_at_rest(self, host, user, namespace, spread=1e-4, timeout=60.0):
        """The joints of `namespace` once a second of its joint_states (50 messages) stays
        within `spread` rad: a transient (a brake on a busy machine) has died out."""
        deadline = time.monotonic() + timeout
        while True:
            window = self.joint_states(host, user, namespace, count=50)
            if all(max(q[k] for q in window) - min(q[k] for q in window) <= spread for k in range(len(window[0]))):
                return window[-1]
            assert time.monotonic() < deadline, f"{namespace} did not come to rest within {timeout:.0f} s: {window[0]} … {window[-1]}"

    def log(self, name):
        return self.procs[name].output


@contextlib.contextmanager
def classroom(tag, hosts, roster, *init_flags):
    """A `Lab` on `hosts` (one of them `router`) with the configurations `braco classroom init`
    writes for `roster` (in `lab.configs`; `init_flags` such as `--plain`) and the router
    started; everything is stopped and removed afterwards."""
    need_root()
    configs = pathlib.Path(tempfile.mkdtemp())
    try:
        (configs / "roster.txt").write_text(roster)
        r = subprocess.run([BRACO, "classroom", "init", "--roster", str(configs / "roster.txt"), "--out", str(configs),
                            "--router-host", hosts["router"], *init_flags], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        with Network(f"{tag}{os.getpid() % 10000}", hosts) as net:
            lab = Lab(net, configs)
            try:
                lab.start("router", "router", "router", "--config", configs / "router.json5").wait_for("listening on")
                yield lab
            finally:
                lab.stop_all()
    finally:
        shutil.rmtree(configs, ignore_errors=True)
