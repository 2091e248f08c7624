"""braco's messages for Python: encode and decode them exactly as the Rust nodes do.

Standard library only: copy this file next to your script, or add ``msgs/python`` to
``PYTHONPATH``. Messages are plain ``dict`` objects shaped like their JSON form
(``{"stamp": 0.0, "name": [...], "position": [...], ...}``).

    import braco_msgs
    payload = braco_msgs.encode("JointGoal", {"position": [0.5, 0.2, -0.3]})
    msg = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding))

Wire format: postcard (https://postcard.jamesmunns.com/wire-format): unsigned integers as
LEB128 varints, f64 as 8 little-endian bytes, bool as one byte, strings and sequences
prefixed by a varint length, ``Option`` as a 0/1 byte then the value, enums as a varint
variant index, structs and fixed arrays as their fields in order. The schemas below follow
``msgs/src/types.rs`` field by field; ``msgs/python/test_vectors.json``, written by the Rust
side, checks them.
"""

import json
import struct

POSTCARD_ENCODING = "application/postcard"
JSON_ENCODING = "application/json"

F64 = ("f64",)
U64 = ("u64",)
BOOL = ("bool",)
STR = ("str",)


def seq(t):
    return ("seq", t)


def opt(t):
    return ("opt", t)


def arr(t, n):
    return ("arr", t, n)


def enum(*variants):
    return ("enum", variants)


def struct_(name):
    return ("struct", name)


LOG_LEVEL = enum("debug", "info", "warn", "error")
MOTION_STATUS = enum("succeeded", "rejected", "timed_out", "preempted", "aborted")

# Field name, type, default (for fields a JSON message may leave out). Order is wire order.
SCHEMAS = {
    "Float64": [("data", F64, None)],
    "Bool": [("data", BOOL, None)],
    "UInt64": [("data", U64, None)],
    "JointState": [
        ("stamp", F64, 0.0),
        ("name", seq(STR), None),
        ("position", seq(F64), []),
        ("velocity", seq(F64), []),
        ("effort", seq(F64), []),
    ],
    "JointEfforts": [
        ("stamp", F64, 0.0),
        ("step", U64, 0),
        ("name", seq(STR), None),
        ("effort", seq(F64), None),
    ],
    "JointPositions": [
        ("stamp", F64, 0.0),
        ("step", U64, 0),
        ("name", seq(STR), None),
        ("position", seq(F64), None),
    ],
    "JointControllerState": [
        ("stamp", F64, None),
        ("joint", STR, None),
        ("set_point", F64, None),
        ("process_value", F64, None),
        ("process_value_dot", F64, None),
        ("error", F64, None),
        ("time_step", F64, None),
        ("command", F64, None),
        ("p", F64, None),
        ("i", F64, None),
        ("d", F64, None),
        ("i_clamp", F64, None),
        ("antiwindup", BOOL, None),
    ],
    "StepResponse": [
        ("stamp", F64, None),
        ("controller", STR, None),
        ("joint", STR, None),
        ("from", F64, None),
        ("to", F64, None),
        ("rise_time", F64, None),
        ("overshoot", F64, None),
        ("settling_time", F64, None),
        ("band", F64, None),
        ("steady_state_error", F64, None),
        ("settled", BOOL, None),
    ],
    "Point": [("x", F64, None), ("y", F64, None), ("z", F64, None)],
    "Quaternion": [("x", F64, None), ("y", F64, None), ("z", F64, None), ("w", F64, None)],
    "Pose": [("position", struct_("Point"), None), ("orientation", struct_("Quaternion"), None)],
    "PoseStamped": [
        ("stamp", F64, None),
        ("frame_id", STR, None),
        ("child_frame_id", STR, None),
        ("pose", struct_("Pose"), None),
    ],
    "LinkPoses": [("stamp", F64, None), ("name", seq(STR), None), ("pose", seq(struct_("Pose")), None)],
    "Clock": [("clock", F64, None), ("step", U64, None)],
    "JointGoal": [
        ("id", STR, ""),
        ("name", seq(STR), []),
        ("position", seq(F64), None),
        ("duration", opt(F64), None),
    ],
    "PoseGoal": [
        ("id", STR, ""),
        ("position", arr(F64, 3), None),
        ("orientation", opt(arr(F64, 4)), None),
        ("tip", opt(STR), None),
        ("branch", opt(STR), None),
        ("cartesian", BOOL, False),
        ("duration", opt(F64), None),
    ],
    "VelocityGoal": [
        ("id", STR, ""),
        ("linear", arr(F64, 3), None),
        ("duration", F64, None),
    ],
    "CollisionCheck": [
        ("configurations", seq(seq(F64)), None),
        ("motion", BOOL, False),
    ],
    "CollisionReport": [
        ("free", seq(BOOL), None),
        ("contact", STR, ""),
    ],
    "TrajectoryGoal": [
        ("id", STR, ""),
        ("profile", STR, None),
        ("via", seq(seq(F64)), None),
        ("times", seq(F64), []),
        ("max_velocity", seq(F64), None),
        ("max_acceleration", seq(F64), None),
        ("dt", F64, None),
    ],
    "Jacobian": [
        ("name", seq(STR), []),
        ("position", seq(F64), []),
        ("matrix", seq(F64), []),
        ("manipulability", F64, 0.0),
        ("message", STR, ""),
    ],
    "MotionResult": [
        ("stamp", F64, None),
        ("id", STR, None),
        ("status", MOTION_STATUS, None),
        ("message", STR, None),
        ("name", seq(STR), None),
        ("commanded", seq(F64), None),
        ("measured", seq(F64), None),
        ("predicted", struct_("Pose"), None),
        ("reached", struct_("Pose"), None),
        ("position_error", F64, None),
        ("time_to_settle", F64, None),
        ("solutions", seq(seq(F64)), None),
    ],
    "JointTrajectoryPoint": [
        ("positions", seq(F64), None),
        ("velocities", seq(F64), []),
        ("accelerations", seq(F64), []),
        ("effort", seq(F64), []),
        ("time_from_start", F64, None),
    ],
    "JointTrajectory": [
        ("stamp", F64, 0.0),
        ("joint_names", seq(STR), None),
        ("points", seq(struct_("JointTrajectoryPoint")), None),
    ],
    "Log": [
        ("stamp", F64, None),
        ("level", LOG_LEVEL, None),
        ("node", STR, None),
        ("key", STR, None),
        ("msg", STR, None),
    ],
    "SceneObject": [
        ("name", STR, None),
        ("shape", STR, ""),
        ("size", seq(F64), []),
        ("pose", struct_("Pose"), {"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}),
        ("mesh", STR, ""),
    ],
    "PlanningScene": [
        ("stamp", F64, 0.0),
        ("frame_id", STR, ""),
        ("objects", seq(struct_("SceneObject")), []),
    ],
    "PlanGoal": [
        ("id", STR, ""),
        ("name", seq(STR), []),
        ("position", seq(F64), []),
        ("target", opt(arr(F64, 3)), None),
        ("orientation", opt(arr(F64, 4)), None),
        ("start", seq(F64), []),
        ("seed", U64, 0),
        ("max_iterations", opt(U64), None),
        ("time_limit", opt(F64), None),
    ],
    "PlanResult": [
        ("stamp", F64, None),
        ("id", STR, None),
        ("status", MOTION_STATUS, None),
        ("message", STR, None),
        ("name", seq(STR), None),
        ("path", seq(seq(F64)), None),
        ("trajectory", struct_("JointTrajectory"), None),
        ("iterations", U64, None),
        ("planning_time", F64, None),
        ("measured", seq(F64), None),
    ],
}

_OPTIONAL = object()


class DecodeError(ValueError):
    """A payload that is not the expected message; the text says what was wrong."""


def _put_varint(out, n):
    if n < 0:
        raise ValueError(f"negative value {n} for an unsigned field")
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return


def _enc(out, t, v, path):
    kind = t[0]
    if kind == "f64":
        out += struct.pack("<d", float(v))
    elif kind == "u64":
        _put_varint(out, int(v))
    elif kind == "bool":
        out.append(1 if v else 0)
    elif kind == "str":
        b = str(v).encode("utf-8")
        _put_varint(out, len(b))
        out += b
    elif kind == "seq":
        _put_varint(out, len(v))
        for i, x in enumerate(v):
            _enc(out, t[1], x, f"{path}[{i}]")
    elif kind == "arr":
        if len(v) != t[2]:
            raise ValueError(f"{path}: expected {t[2]} numbers, got {len(v)}")
        for i, x in enumerate(v):
            _enc(out, t[1], x, f"{path}[{i}]")
    elif kind == "opt":
        if v is None:
            out.append(0)
        else:
            out.append(1)
            _enc(out, t[1], v, path)
    elif kind == "enum":
        if v not in t[1]:
            raise ValueError(f"{path}: {v!r} is not one of {list(t[1])}")
        _put_varint(out, t[1].index(v))
    elif kind == "struct":
        _enc_struct(out, t[1], v, path)
    else:  # pragma: no cover
        raise AssertionError(kind)


def _enc_struct(out, type_name, msg, path):
    if not isinstance(msg, dict):
        raise ValueError(f"{path}: expected an object for {type_name}, got {msg!r}")
    fields = SCHEMAS[type_name]
    unknown = set(msg) - {f[0] for f in fields}
    if unknown:
        raise ValueError(f"{path}: unknown field(s) {sorted(unknown)} for {type_name}")
    for name, t, default in fields:
        if name in msg:
            v = msg[name]
        elif default is not None or t[0] == "opt":
            v = default
        else:
            raise ValueError(f"{path}: missing field `{name}` of {type_name}")
        _enc(out, t, v, f"{path}.{name}")


def encode(type_name, msg, fmt="postcard"):
    """Encodes ``msg`` (a dict) as ``type_name``; returns ``(payload, encoding)``."""
    if type_name not in SCHEMAS:
        raise ValueError(f"unknown message type {type_name!r}; known: {', '.join(SCHEMAS)}")
    if fmt == "json":
        return json.dumps(msg).encode(), JSON_ENCODING
    out = bytearray()
    _enc_struct(out, type_name, msg, type_name)
    return bytes(out), f"{POSTCARD_ENCODING};{type_name}"


class _Reader:
    def __init__(self, data):
        self.data = data
        self.pos = 0

    def take(self, n):
        if self.pos + n > len(self.data):
            raise DecodeError(f"payload ends early at byte {self.pos} (needs {n} more)")
        b = self.data[self.pos : self.pos + n]
        self.pos += n
        return b

    def varint(self):
        n = shift = 0
        while True:
            b = self.take(1)[0]
            n |= (b & 0x7F) << shift
            if not b & 0x80:
                return n
            shift += 7
            if shift > 70:
                raise DecodeError("varint too long")


def _dec(r, t):
    kind = t[0]
    if kind == "f64":
        return struct.unpack("<d", r.take(8))[0]
    if kind == "u64":
        return r.varint()
    if kind == "bool":
        b = r.take(1)[0]
        if b > 1:
            raise DecodeError(f"invalid bool byte {b}")
        return b == 1
    if kind == "str":
        n = r.varint()
        try:
            return r.take(n).decode("utf-8")
        except UnicodeDecodeError as e:
            raise DecodeError(f"string is not UTF-8: {e}") from None
    if kind == "seq":
        return [_dec(r, t[1]) for _ in range(r.varint())]
    if kind == "arr":
        return [_dec(r, t[1]) for _ in range(t[2])]
    if kind == "opt":
        tag = r.take(1)[0]
        if tag > 1:
            raise DecodeError(f"invalid option tag {tag}")
        return _dec(r, t[1]) if tag else None
    if kind == "enum":
        i = r.varint()
        if i >= len(t[1]):
            raise DecodeError(f"enum variant {i} out of range")
        return t[1][i]
    if kind == "struct":
        return {name: _dec(r, ft) for name, ft, _ in SCHEMAS[t[1]]}
    raise AssertionError(kind)  # pragma: no cover


def decode_postcard(type_name, payload):
    """Decodes postcard bytes as ``type_name``; raises DecodeError on bad bytes."""
    if type_name not in SCHEMAS:
        raise DecodeError(f"unknown message type {type_name!r}")
    r = _Reader(bytes(payload))
    msg = _dec(r, struct_(type_name))
    if r.pos != len(r.data):
        raise DecodeError(f"{len(r.data) - r.pos} trailing bytes after a {type_name}")
    return msg


def decode(payload, encoding="", type_name=None):
    """Decodes a payload by its Zenoh encoding (``str(sample.encoding)``).

    Postcard payloads name their type in the encoding's schema; JSON payloads are returned
    as parsed. Pass ``type_name`` to insist on a type.
    """
    payload = bytes(payload)
    base, _, schema = str(encoding).partition(";")
    if base == POSTCARD_ENCODING:
        t = schema or type_name
        if type_name and schema and schema != type_name:
            raise DecodeError(f"expected a {type_name}, the payload is a {schema}")
        if not t:
            raise DecodeError("postcard payload without a schema: pass type_name")
        return decode_postcard(t, payload)
    try:
        return json.loads(payload.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as e:
        raise DecodeError(f"not JSON and not tagged postcard ({encoding or 'untagged'}): {e}") from None
