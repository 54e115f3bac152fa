"""A strict, bounded YAML reader for specs and reports.

``yaml.safe_load`` resolves duplicate keys silently (last one wins), expands
aliases without bound (an alias bomb), recurses once per nesting level (a
RecursionError 3000 lists deep), reads numbers by YAML 1.1 (``1e-3`` is a
string, ``1:30`` is sexagesimal 90) and reads the whole file whatever its
size.  This module keeps the parser of the safe-loader family (the C one,
``yaml.CSafeLoader``, where PyYAML was built with libyaml) but builds the
Python objects itself, from the parser's event stream, in one loop without
recursion:

* the file size is checked before anything is parsed (:data:`MAX_BYTES`);
* a duplicate key is refused naming the key and the lines of both;
* anchors and aliases are refused (a spec never needs them); a report, whose
  writer shares repeated lists, may use them, expanded with a bound;
* nesting deeper than :data:`MAX_DEPTH` is refused when it is reached;
* plain scalars are resolved by the YAML 1.2 core schema: ``1e-3`` and
  ``1E3`` are numbers, ``1:30`` and ``0b11`` are strings, ``yes``/``on`` are
  strings, ``.nan``/``.inf`` are floats (the spec schema refuses them);
* an integer of more than :data:`MAX_INT_DIGITS` digits is refused;
* only the standard tags ``!!str !!int !!float !!bool !!null !!map !!seq``
  are accepted.

Every failure is a :class:`~contacts.errors.SpecError` with one line; values
are cut before they are formatted.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from contacts.errors import SpecError

MAX_BYTES = 1_000_000  # a spec is a few hundred bytes; 1 MB leaves room for comments
MAX_DEPTH = 32  # a spec nests 3 levels
MAX_INT_DIGITS = 30
MAX_NODES = 200_000  # scalars + collections in one document

Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
C_LOADER = Loader is not yaml.SafeLoader

# YAML 1.2 core schema (https://yaml.org/spec/1.2.2/#1032-tag-resolution)
_NULL = re.compile(r"(?:~|null|Null|NULL|)\Z")
_TRUE = re.compile(r"(?:true|True|TRUE)\Z")
_FALSE = re.compile(r"(?:false|False|FALSE)\Z")
_INT10 = re.compile(r"[-+]?[0-9]+\Z")
_INT8 = re.compile(r"0o[0-7]+\Z")
_INT16 = re.compile(r"0x[0-9a-fA-F]+\Z")
_FLOAT = re.compile(r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?\Z")
_INF = re.compile(r"[-+]?\.(?:inf|Inf|INF)\Z")
_NAN = re.compile(r"\.(?:nan|NaN|NAN)\Z")

_STD = "tag:yaml.org,2002:"
_SCALAR_TAGS = {f"{_STD}{t}" for t in ("str", "int", "float", "bool", "null")}


def _line(mark) -> int:
    return mark.line + 1 if mark is not None else 0


def _int(text: str, field: str, line: int) -> int:
    digits = text.lstrip("+-")
    if digits.startswith(("0o", "0x")):
        digits = digits[2:]
    if len(digits) > MAX_INT_DIGITS:
        raise SpecError(field, f"{text[:20]}... ({len(digits)} digits)",
                        f"integer of more than {MAX_INT_DIGITS} digits is out of range (line {line})")
    if text.startswith("0o"):
        return int(text[2:], 8)
    if text.startswith("0x"):
        return int(text[2:], 16)
    return int(text, 10)


def resolve_plain(text: str, field: str = "spec", line: int = 0) -> Any:
    """A plain (unquoted, untagged) scalar read by the YAML 1.2 core schema."""
    if _NULL.match(text):
        return None
    if _TRUE.match(text):
        return True
    if _FALSE.match(text):
        return False
    if _INT10.match(text) or _INT8.match(text) or _INT16.match(text):
        return _int(text, field, line)
    if _FLOAT.match(text):
        return float(text)
    if _INF.match(text):
        return float("-inf") if text.startswith("-") else float("inf")
    if _NAN.match(text):
        return float("nan")
    return text


def _tagged(tag: str, text: str, field: str, line: int) -> Any:
    if tag == f"{_STD}str":
        return text
    value = resolve_plain(text, field, line)
    want = tag[len(_STD):]
    if want == "float" and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    ok = {"int": int, "float": float, "bool": bool, "null": type(None)}[want]
    if not isinstance(value, ok) or (want == "int" and isinstance(value, bool)):
        raise SpecError(field, text, f"is not a valid !!{want} (line {line})")
    return value


class _Frame:
    __slots__ = ("kind", "value", "key", "key_line", "lines", "path", "anchor", "size")

    def __init__(self, kind: str, path: str, anchor: str | None = None) -> None:
        self.anchor = anchor
        self.size = 1  # nodes below and including this one, aliases expanded
        self.kind = kind  # "map" or "seq"
        self.value: Any = {} if kind == "map" else []
        self.key: Any = _NO_KEY
        self.key_line = 0
        self.lines: dict = {}
        self.path = path


_NO_KEY = object()


def _child_path(frame: _Frame | None) -> str:
    if frame is None:
        return "spec"
    if len(frame.path) > 80:
        return frame.path[:77] + "..."
    if frame.kind == "seq":
        return f"{frame.path}[{len(frame.value)}]"
    if frame.key is _NO_KEY:
        return frame.path  # this node is a key
    key = str(frame.key)[:40]
    return key if frame.path == "spec" else f"{frame.path}.{key}"


class _Builder:
    """The Python objects built, without recursion, from one document's parser events."""

    def __init__(self, source: str, max_depth: int, max_nodes: int, aliases: bool) -> None:
        self.source = source
        self.max_depth = max_depth
        self.max_nodes = max_nodes
        self.aliases = aliases
        self.stack: list[_Frame] = []
        self.root: Any = None
        self.nodes = 0
        self.anchors: dict[str, tuple[Any, int]] = {}

    def event(self, ev: Any) -> None:
        """Take one parser event into the tree."""
        if isinstance(ev, (yaml.StreamStartEvent, yaml.StreamEndEvent, yaml.DocumentEndEvent)):
            return
        if isinstance(ev, yaml.DocumentStartEvent):
            if self.root is not None or self.nodes:
                raise SpecError(self.source, "---", f"holds more than one YAML document "
                                f"(line {_line(ev.start_mark)})")
            return
        line = _line(ev.start_mark)
        top = self.stack[-1] if self.stack else None
        if isinstance(ev, yaml.AliasEvent):
            self._alias(ev, line, top)
            return
        if isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            self._end()
            return
        anchor = getattr(ev, "anchor", None)
        if anchor is not None and not self.aliases:
            raise SpecError(_child_path(top), f"&{anchor[:20]}",
                            f"YAML anchors are not accepted (line {line})")
        self.nodes += 1
        if self.nodes > self.max_nodes:
            raise SpecError(self.source, f"{self.nodes} nodes",
                            f"has more than {self.max_nodes} YAML nodes")
        path = _child_path(top)
        if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            self._start(ev, line, top, anchor, path)
        else:
            self._scalar(ev, line, top, anchor, path)

    def _alias(self, ev: Any, line: int, top: _Frame | None) -> None:
        """An alias: the anchored object itself, its expanded size counted against the bound."""
        if not self.aliases:
            raise SpecError(_child_path(top), f"*{ev.anchor[:20]}",
                            f"YAML aliases are not accepted (line {line})")
        if ev.anchor not in self.anchors:
            raise SpecError(_child_path(top), f"*{ev.anchor[:20]}",
                            f"alias of an unknown or unfinished anchor (line {line})")
        value, size = self.anchors[ev.anchor]
        self.nodes += size
        if self.nodes > self.max_nodes:
            raise SpecError(self.source, f"*{ev.anchor[:20]}", f"aliases expand to more than "
                            f"{self.max_nodes} YAML nodes (line {line})")
        if top is None:
            self.root = value
        elif top.kind == "map" and top.key is _NO_KEY:
            raise SpecError(_child_path(top), f"*{ev.anchor[:20]}",
                            f"an alias cannot be a mapping key (line {line})")
        else:
            _attach(self.stack, value, size)

    def _end(self) -> None:
        """The end of a mapping or sequence: attach it to its parent (or make it the root)."""
        done = self.stack.pop()
        value = done.value
        if done.anchor is not None:
            self.anchors[done.anchor] = (value, done.size)
        _attach(self.stack, value, done.size)
        if not self.stack:
            self.root = value

    def _start(self, ev: Any, line: int, top: _Frame | None, anchor: str | None,
               path: str) -> None:
        """The start of a mapping or sequence: check its tag, place and depth, open its frame."""
        tag = ev.tag
        kind = "map" if isinstance(ev, yaml.MappingStartEvent) else "seq"
        if tag not in (None, "!", f"{_STD}{kind}"):
            raise SpecError(path, tag, f"tag is not accepted (line {line})")
        if top is not None and top.kind == "map" and top.key is _NO_KEY:
            raise SpecError(path, f"<{kind}>", f"a mapping key must be a scalar (line {line})")
        if len(self.stack) >= self.max_depth:
            raise SpecError(path, f"depth {len(self.stack) + 1}",
                            f"nesting deeper than {self.max_depth} levels is not accepted "
                            f"(line {line})")
        frame = _Frame(kind, path, anchor)
        frame.key_line = line
        self.stack.append(frame)

    def _scalar(self, ev: Any, line: int, top: _Frame | None, anchor: str | None,
                path: str) -> None:
        """A scalar: resolve it, then make it the root, a mapping key or a value."""
        tag = ev.tag
        if tag is None or tag == "!":
            if tag is None and ev.implicit[0] and not ev.style:
                value = resolve_plain(ev.value, path, line)
            else:
                value = ev.value
        elif tag in _SCALAR_TAGS:
            value = _tagged(tag, ev.value, path, line)
        else:
            raise SpecError(path, tag, f"tag is not accepted (line {line})")
        if anchor is not None:
            self.anchors[anchor] = (value, 1)
        if top is None:
            self.root = value
        elif top.kind == "map" and top.key is _NO_KEY:
            if value in top.lines:
                raise SpecError(_key_path(top, value), value,
                                f"duplicate key (lines {top.lines[value]} and {line})")
            top.key, top.key_line = value, line
            top.lines[value] = line
        else:
            _attach(self.stack, value, 1)


def loads(text: str, *, source: str = "spec", max_depth: int = MAX_DEPTH,
          max_nodes: int = MAX_NODES, aliases: bool = False) -> Any:
    """Parse one YAML document strictly (see the module docstring).  ``source`` names
    the input in messages about the document as a whole.

    With ``aliases`` (reports, whose writer shares repeated lists), anchors and aliases
    are accepted: an alias is the anchored object itself (not a copy), and the document
    with every alias expanded may hold at most ``max_nodes`` nodes (so an alias bomb is
    refused as soon as its expansion passes the bound)."""
    loader = Loader(text)
    builder = _Builder(source, max_depth, max_nodes, aliases)
    try:
        while True:
            ev = loader.get_event()
            if ev is None:
                break
            builder.event(ev)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "unknown line"
        problem = getattr(exc, "problem", None) or type(exc).__name__
        raise SpecError(source, problem, f"is not valid YAML ({where})") from None
    except (TypeError, RecursionError) as exc:  # unhashable key and the like
        raise SpecError(source, type(exc).__name__, "is not a plain YAML document") from None
    finally:
        loader.dispose()
    return builder.root


def _key_path(frame: _Frame, key: Any) -> str:
    k = str(key)[:40]
    return k if frame.path == "spec" else f"{frame.path}.{k}"


def _attach(stack: list[_Frame], value: Any, size: int) -> None:
    if not stack:
        return
    top = stack[-1]
    top.size += size
    if top.kind == "seq":
        top.value.append(value)
    else:
        top.value[top.key] = value
        top.key = _NO_KEY


def load_file(path: str | Path, *, what: str = "spec", max_bytes: int = MAX_BYTES,
              max_depth: int = MAX_DEPTH, max_nodes: int = MAX_NODES, aliases: bool = False) -> Any:
    """Read and parse a YAML file, refusing it before parsing when it is too large."""
    text = read_text(path, what=what, max_bytes=max_bytes)
    return loads(text, source=what, max_depth=max_depth, max_nodes=max_nodes, aliases=aliases)


def read_text(path: str | Path, *, what: str = "spec", max_bytes: int = MAX_BYTES) -> str:
    """A file's text: a regular file of at most ``max_bytes`` bytes of UTF-8 with no NUL,
    or a :class:`SpecError` naming ``what``."""
    p = Path(path)
    if not p.exists():
        raise SpecError(what, str(p), "file does not exist")
    if not p.is_file():
        raise SpecError(what, str(p), "is not a regular file")
    try:
        with p.open("rb") as fh:
            raw = fh.read(max_bytes + 1)
    except OSError as exc:
        raise SpecError(what, str(p), f"cannot be read ({type(exc).__name__})") from None
    if len(raw) > max_bytes:
        raise SpecError(what, str(p), f"is larger than {max_bytes} bytes (the limit for a {what})")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(what, str(p), f"is not UTF-8 text (byte {exc.start})") from None
    if "\x00" in text:
        raise SpecError(what, str(p), "contains a NUL byte")
    return text
