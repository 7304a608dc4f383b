"""The answer channel: what the child writes, and the parent's bounded reading of it.

Every byte the child writes is the learner's (the child runs their code, and a notebook's
code runs before anything else in it), so the parent reads it as a parser of hostile
input: nothing it reads is unpickled, and every part of the reading is bounded.

A message is one frame, ``!II`` (the header's length, the buffers' length), then a
UTF-8 JSON header, then the raw bytes of the arrays it names. The header is a JSON
list, ``[tag, ...]`` (see :data:`SHAPES`), whose values are plain JSON (null, true,
numbers, strings, lists) or objects tagged ``"$"``:

- ``{"$": "tuple", "items": [...]}``, ``{"$": "complex", "re": x, "im": y}``,
- ``{"$": "dict", "items": [[key, value], ...]}`` (any plain key),
- ``{"$": "array", "dtype": "<f8", "shape": [...], "buffer": k}`` (the k-th buffer, whose
  length the header's ``"sizes"`` gives),
- ``{"$": "opaque", "type": name, "text": repr}``.

:func:`decode` checks the sizes first (:data:`HEADER_BYTES`, :data:`BUFFER_BYTES`), then
the nesting and the number of items with one vectorised pass over the header (strings
blanked), then lets :mod:`json` build it (linear in the header's size, its recursion
bounded by the depth already checked), then each tagged object's exact keys and types,
each array's dtype (numbers or short strings, never objects) and size, all before a
deadline.
"""

from __future__ import annotations

import json
import re
import struct
import time
from typing import Any

import numpy as np

from .protocol import Opaque

PREFIX = struct.Struct("!II")
HEADER_BYTES = 1 << 20  # JSON: a 4,000-item list of ints is ~20 KB
BUFFER_BYTES = 16 << 20  # the arrays of one answer
MAX_FRAME = PREFIX.size + HEADER_BYTES + BUFFER_BYTES
MAX_DEPTH = 40  # nesting of the header (an answer may nest 32 levels, a message 3 more)
MAX_ITEMS = 100_000  # JSON values in one header
MAX_TEXT = 2000  # characters of a string the parent keeps
MAX_INT_DIGITS = 4000  # a longer int is sent as an Opaque description
_DTYPE = re.compile(r"[<>|=]?(?:b1|[iu][1248]|f[248]|c(?:8|16)|U\d{1,3})")
_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"', re.DOTALL)
_STEP = np.zeros(256, dtype=np.int8)  # +1 for an opening bracket, -1 for a closing one
_STEP[list(b"[{")], _STEP[list(b"]}")] = 1, -1
_COMMA = ord(",")


class ChannelError(ValueError):
    """Bytes from the child that are not a message of the channel; the message says why."""


# -- the child's side ----------------------------------------------------------------------


def encode(message: tuple[Any, ...] | list[Any]) -> bytes:
    """One frame of ``message`` (plain data: see :mod:`.plain`); raises on anything else."""
    buffers: list[bytes] = []
    header = json.dumps(
        {"m": [_encode(part, buffers) for part in message], "sizes": [len(b) for b in buffers]},
        allow_nan=True,
        separators=(",", ":"),
    ).encode("utf-8")
    body = b"".join(buffers)
    if len(header) > HEADER_BYTES or len(body) > BUFFER_BYTES:
        raise ChannelError("too large to send")
    return PREFIX.pack(len(header), len(body)) + header + body


def _encode(value: Any, buffers: list[bytes]) -> Any:
    kind = type(value)
    if value is None or kind in (bool, float, str):
        return value
    if kind is int:
        if value.bit_length() > MAX_INT_DIGITS * 3:
            digits = int(value.bit_length() * 0.30103) + 1
            return _opaque(Opaque("int", f"an integer of about {digits} digits"))
        return value
    if kind is list:
        return [_encode(v, buffers) for v in value]
    if kind is tuple:
        return {"$": "tuple", "items": [_encode(v, buffers) for v in value]}
    if kind is complex:
        return {"$": "complex", "re": value.real, "im": value.imag}
    if kind is dict:
        items = [[_encode(k, buffers), _encode(v, buffers)] for k, v in value.items()]
        return {"$": "dict", "items": items}
    if kind is np.ndarray:
        buffers.append(value.tobytes(order="C"))
        return {"$": "array", "dtype": value.dtype.str, "shape": list(value.shape),
                "buffer": len(buffers) - 1}  # fmt: skip
    if kind is Opaque:
        return _opaque(value)
    raise ChannelError(f"a {kind.__name__} is not plain data")


def _opaque(value: Opaque) -> dict[str, Any]:
    return {"$": "opaque", "type": value.type_name[:200], "text": value.text[:MAX_TEXT]}


# -- the parent's side ---------------------------------------------------------------------

# the parts after the tag of each message: "int" a case index, "str" a text, "strs" a list
# of texts (the exception's built-in classes, the loader's notes), "any" plain data
SHAPES: dict[str, tuple[str, ...]] = {
    "loaded": ("bool", "strs"),
    "load-error": ("str", "strs", "str", "str"),
    "begin": ("int",),
    "returned": ("int",),
    "raised": ("int", "str", "strs", "str"),
    "message": ("int", "str"),
    "answer": ("int", "any"),
    "malformed": ("int", "str"),
}


def frame_size(prefix: bytes) -> int:
    """The whole length of the frame that begins with ``prefix`` (its first 8 bytes)."""
    header, body = PREFIX.unpack(prefix)
    if header > HEADER_BYTES or body > BUFFER_BYTES:
        raise ChannelError("a frame larger than the channel carries")
    return PREFIX.size + header + body


def decode(frame: bytes, deadline: float) -> tuple[Any, ...]:
    """The message in ``frame``, checked against :data:`SHAPES`; :class:`ChannelError` if
    it is not one, or if reading it would pass ``deadline`` (``time.monotonic``)."""
    if len(frame) < PREFIX.size or frame_size(frame[: PREFIX.size]) != len(frame):
        raise ChannelError("a frame of the wrong length")
    size = PREFIX.unpack(frame[: PREFIX.size])[0]
    view = memoryview(frame)  # the buffers are read in place, not copied
    header, body = bytes(view[PREFIX.size : PREFIX.size + size]), view[PREFIX.size + size :]
    _check_shape(header)
    _in_time(deadline)
    try:
        top = json.loads(header.decode("utf-8"), object_pairs_hook=_pairs)
    except (ValueError, RecursionError) as exc:
        raise ChannelError(f"an unreadable header ({type(exc).__name__})") from None
    _in_time(deadline)
    if type(top) is not _Tagged or set(top.pairs) != {"m", "sizes"}:
        raise ChannelError("not a message")
    buffers = _buffers(top.pairs["sizes"], body)
    message = top.pairs["m"]
    if type(message) is not list or not message or message[0] not in SHAPES:
        raise ChannelError("not a message")
    shape = SHAPES[message[0]]
    if len(message) != 1 + len(shape):
        raise ChannelError(f"a {message[0]!r} message of the wrong length")
    parts = [_part(kind, part, buffers) for kind, part in zip(shape, message[1:], strict=True)]
    _in_time(deadline)
    return (message[0], *parts)


def _in_time(deadline: float) -> None:
    if time.monotonic() > deadline:
        raise ChannelError("a message that took too long to read")


def _check_shape(header: bytes) -> None:
    """Depth and item count of the JSON ``header``, strings blanked, in one numpy pass
    (memory: a few bytes per byte of the header, whatever it claims)."""
    codes = np.frombuffer(_STRING.sub(b'""', header), dtype=np.uint8)
    step = _STEP[codes]
    depth = np.cumsum(step, dtype=np.int32)
    if depth.size and (depth.max() > MAX_DEPTH or depth.min() < 0):
        raise ChannelError(f"nested more than {MAX_DEPTH} levels deep")
    if int(np.count_nonzero(codes == _COMMA)) + int(np.count_nonzero(step > 0)) > MAX_ITEMS:
        raise ChannelError(f"more than {MAX_ITEMS} items")


class _Tagged:
    """A JSON object, as its pairs (built by :func:`json.loads`, read by :func:`_value`)."""

    __slots__ = ("pairs",)

    def __init__(self, pairs: dict[str, Any]) -> None:
        self.pairs = pairs


def _pairs(pairs: list[tuple[str, Any]]) -> _Tagged:
    keys = [k for k, _ in pairs]
    if len(set(keys)) != len(keys):
        raise ValueError("a key twice")
    return _Tagged(dict(pairs))


def _buffers(sizes: Any, body: memoryview) -> list[memoryview]:
    if type(sizes) is not list or not all(type(s) is int and s >= 0 for s in sizes):
        raise ChannelError("the buffers' sizes are not sizes")
    if sum(sizes) != len(body):
        raise ChannelError("the buffers' sizes do not add up")
    offsets = np.cumsum([0, *sizes]).tolist()
    return [body[a:b] for a, b in zip(offsets[:-1], offsets[1:], strict=True)]


def _part(kind: str, part: Any, buffers: list[memoryview]) -> Any:
    if kind == "any":
        return _value(part, buffers)
    if kind == "int" and type(part) is int and 0 <= part < 1 << 31:
        return part
    if kind == "bool" and type(part) is bool:
        return part
    if kind == "str" and type(part) is str:
        return _cut(part)
    if kind == "strs" and type(part) is list and all(type(s) is str for s in part):
        return tuple(_cut(s) for s in part)
    raise ChannelError(f"a message part that is not {kind}")


def _cut(text: str) -> str:
    return text if len(text) <= MAX_TEXT else text[:MAX_TEXT] + " ..."


_KEYS = {
    "tuple": {"$", "items"},
    "complex": {"$", "re", "im"},
    "dict": {"$", "items"},
    "array": {"$", "dtype", "shape", "buffer"},
    "opaque": {"$", "type", "text"},
}


def _value(value: Any, buffers: list[memoryview]) -> Any:
    """Plain data from a decoded header value (depth already bounded by the header's)."""
    kind = type(value)
    if value is None or kind in (bool, int, float, str):
        return value
    if kind is list:
        return [_value(v, buffers) for v in value]
    if kind is not _Tagged:
        raise ChannelError("not plain data")
    pairs = value.pairs
    tag = pairs.get("$")
    if tag not in _KEYS or set(pairs) != _KEYS[tag]:
        raise ChannelError("a tagged object of the wrong form")
    if tag == "tuple" and type(pairs["items"]) is list:
        return tuple(_value(v, buffers) for v in pairs["items"])
    if tag == "complex" and all(type(pairs[k]) in (int, float) for k in ("re", "im")):
        return complex(pairs["re"], pairs["im"])
    if tag == "dict" and type(pairs["items"]) is list:
        return dict(_pair(item, buffers) for item in pairs["items"])
    if tag == "array":
        return _array(pairs, buffers)
    if tag == "opaque" and type(pairs["type"]) is str and type(pairs["text"]) is str:
        return Opaque(pairs["type"][:200], _cut(pairs["text"]))
    raise ChannelError(f"a {tag} of the wrong form")


def _pair(item: Any, buffers: list[memoryview]) -> tuple[Any, Any]:
    if type(item) is not list or len(item) != 2:
        raise ChannelError("a dict item that is not a pair")
    key = _value(item[0], buffers)
    try:
        hash(key)
    except TypeError:
        raise ChannelError("a dict key that cannot be a key") from None
    return key, _value(item[1], buffers)


def _array(pairs: dict[str, Any], buffers: list[memoryview]) -> np.ndarray:
    dtype, shape, index = pairs["dtype"], pairs["shape"], pairs["buffer"]
    if type(dtype) is not str or not _DTYPE.fullmatch(dtype):
        raise ChannelError("an array of a dtype the channel does not carry")
    if type(shape) is not list or len(shape) > 32 or any(type(n) is not int for n in shape):
        raise ChannelError("an array shape that is not a shape")
    if any(n < 0 for n in shape):
        raise ChannelError("an array shape that is not a shape")
    if type(index) is not int or not 0 <= index < len(buffers):
        raise ChannelError("an array of no buffer")
    data, dtype_ = buffers[index], np.dtype(dtype)
    count = 1
    for n in shape:
        count *= n
    if count * dtype_.itemsize != len(data):
        raise ChannelError("an array whose buffer is not its size")
    try:
        return np.frombuffer(data, dtype=dtype_).reshape(shape).copy()
    except ValueError:  # e.g. a zero-size array of dimensions too large to index
        raise ChannelError("an array that cannot be built") from None
