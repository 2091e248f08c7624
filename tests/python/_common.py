"""What the Python tests share: where things are, free ports, client configs."""

import json
import os
import pathlib
import socket
import sys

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
