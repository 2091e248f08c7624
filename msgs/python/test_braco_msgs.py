"""The Python codec against the byte test vectors that the Rust side writes."""

import json
import math
import pathlib

import pytest

import braco_msgs

VECTORS = json.loads((pathlib.Path(__file__).parent / "test_vectors.json").read_text())


def same(a, b):
    if isinstance(a, float) or isinstance(b, float):
        return math.isclose(a, b, rel_tol=0, abs_tol=0) or a == b
    if isinstance(a, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    return a == b


def test_every_rust_type_has_a_python_schema():
    assert sorted(VECTORS["types"]) == sorted(braco_msgs.SCHEMAS)


@pytest.mark.parametrize("v", VECTORS["vectors"], ids=lambda v: v["type"])
def test_python_encodes_byte_for_byte_like_rust(v):
    payload, encoding = braco_msgs.encode(v["type"], v["json"])
    assert payload.hex() == v["postcard_hex"]
    assert encoding == f"application/postcard;{v['type']}"


@pytest.mark.parametrize("v", VECTORS["vectors"], ids=lambda v: v["type"])
def test_python_decodes_what_rust_wrote(v):
    msg = braco_msgs.decode(bytes.fromhex(v["postcard_hex"]), f"application/postcard;{v['type']}")
    assert same(msg, v["json"])


def test_fields_with_defaults_may_be_left_out():
    full, _ = braco_msgs.encode("JointGoal", {"id": "", "name": [], "position": [1.0], "duration": None})
    short, _ = braco_msgs.encode("JointGoal", {"position": [1.0]})
    assert full == short


def test_bad_messages_raise_clear_errors():
    with pytest.raises(ValueError, match="missing field `position`"):
        braco_msgs.encode("JointGoal", {})
    with pytest.raises(ValueError, match="unknown field"):
        braco_msgs.encode("JointGoal", {"positon": [1.0]})
    with pytest.raises(braco_msgs.DecodeError, match="ends early"):
        braco_msgs.decode(b"\x05ab", "application/postcard;JointState")
    with pytest.raises(braco_msgs.DecodeError, match="trailing"):
        braco_msgs.decode(bytes(9), "application/postcard;Float64")
    with pytest.raises(braco_msgs.DecodeError, match="not JSON"):
        braco_msgs.decode(b"\xff\xfe", "")
