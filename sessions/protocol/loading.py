"""Reading a protocol file: the YAML loader with its safety limits (size, depth, values after
aliases), validation into a `Protocol`, and the shipped protocols found as package data."""

from __future__ import annotations

import stat
from importlib import resources
from pathlib import Path

import yaml
from pydantic import ValidationError
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from sessions.protocol.models import MAX_DEPTH, MAX_FILE_BYTES, MAX_VALUES, Protocol
from sessions.protocol.problems import PROBLEMS, ProtocolError, got, key_path, short


# -- reading the YAML --------------------------------------------------------------------
class _Refused(Exception):
    """A bound of `_ProtocolLoader` was passed; ``mark`` (a yaml Mark or None) says where."""

    def __init__(self, message: str, mark=None):
        super().__init__(message)
        self.message, self.mark = message, mark


_MERGE = "tag:yaml.org,2002:merge"
_TOO_MANY = f"the YAML expands to more than {MAX_VALUES} values (aliases); write it out or use fewer aliases"
_TOO_LARGE = f"the YAML holds more than {MAX_VALUES} values; a protocol is expected to be far smaller"
_TOO_DEEP = f"nesting deeper than {MAX_DEPTH} levels"


class _ProtocolLoader(yaml.SafeLoader):
    """`yaml.SafeLoader` that refuses duplicate keys, nesting deeper than `MAX_DEPTH` and
    more than `MAX_VALUES` values once aliases are expanded (a "billion laughs" file);
    merge keys (``<<: *defaults``) and ordinary anchors and aliases work as usual."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0

    # composing: bounded while the file is read, before any recursion gets deep
    def compose_node(self, parent, index):
        self._nodes += 1
        if self._nodes > MAX_VALUES:
            raise _Refused(_TOO_LARGE, self.peek_event().start_mark)
        return super().compose_node(parent, index)

    def compose_sequence_node(self, anchor):
        return self._nested(super().compose_sequence_node, anchor)

    def compose_mapping_node(self, anchor):
        return self._nested(super().compose_mapping_node, anchor)

    def _nested(self, compose, anchor):
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _Refused(_TOO_DEEP, self.peek_event().start_mark)
            return compose(anchor)
        finally:
            self._depth -= 1

    def get_single_node(self):
        node = super().get_single_node()
        if node is not None:
            self._check_tree(node)
        return node

    def _check_tree(self, root) -> None:
        """Walk the node graph once (iteratively, each node once): duplicate keys, and the
        size and depth of the data once aliases are expanded."""
        size: dict[int, int] = {}
        depth: dict[int, int] = {}
        open_: set[int] = set()  # the nodes on the current path (an alias to one: a cycle)
        stack = [(root, (), False)]
        while stack:
            node, loc, done = stack.pop()
            kids = _children(node)
            if done:
                open_.discard(id(node))
                size[id(node)] = n = 1 + sum(size[id(k)] for k, _ in kids)
                depth[id(node)] = d = (not isinstance(node, ScalarNode)) + max((depth[id(k)] for k, _ in kids), default=0)
                if n > MAX_VALUES:
                    raise _Refused(_TOO_MANY)
                if d > MAX_DEPTH:
                    raise _Refused(f"{_TOO_DEEP} (aliases expanded)")
                continue
            if id(node) in size:
                continue
            if id(node) in open_:
                raise _Refused(
                    f"{key_path(loc)}: an alias refers to a list or mapping that holds it; expected a finite value", node.start_mark
                )
            if isinstance(node, MappingNode):
                self._check_duplicates(node, loc)
            open_.add(id(node))
            stack.append((node, loc, True))
            stack += [(k, (*loc, *part), False) for k, part in kids if id(k) not in size]

    def _check_duplicates(self, node: MappingNode, loc: tuple) -> None:
        first: dict = {}
        for key, _ in node.value:
            if not isinstance(key, ScalarNode) or key.tag == _MERGE:
                continue  # a merge key may repeat; a non-scalar key is refused by the constructor
            value = self.construct_object(key)
            try:
                ident = (type(value), value)
                seen = first.get(ident)
            except TypeError:
                continue
            if seen is not None:
                raise _Refused(
                    f"{key_path((*loc, key.value))}: duplicate key {key.value!r} (first at line {seen.line + 1}, "
                    f"column {seen.column + 1}); expected each key once",
                    key.start_mark,
                )
            first[ident] = key.start_mark

    # constructing: a value the resolver took for a timestamp or number but is not one
    # (``2020-02-30``, ``!!float abc``) raises ValueError in PyYAML; name where it is
    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep)
        except (ValueError, TypeError, OverflowError) as exc:
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read {short(getattr(node, 'value', ''))} as {node.tag.rsplit(':', 1)[-1]}: {exc}", node.start_mark
            ) from None


def _children(node) -> list[tuple[object, tuple]]:
    """(child node, key path below ``node``) for a sequence's items and a mapping's keys and values."""
    if isinstance(node, SequenceNode):
        return [(child, (i,)) for i, child in enumerate(node.value)]
    if isinstance(node, MappingNode):
        out: list[tuple[object, tuple]] = []
        for key, value in node.value:
            out.append((key, ()))
            part = () if key.tag == _MERGE else ((key.value,) if isinstance(key, ScalarNode) else ("?",))
            out.append((value, part))
        return out
    return []


def _where(path, mark) -> str:
    return f"{path}:{mark.line + 1}:{mark.column + 1}" if mark is not None else str(path)


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def _decode(data: bytes, path) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ProtocolError(
            path, [f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}); expected a YAML file saved as UTF-8"]
        ) from None


def protocol_data(text: str | bytes, path: str | Path = "<protocol>") -> dict:
    """The parsed YAML of a protocol (a mapping), before validation.

    The one place protocol YAML is parsed: every refusal is a `ProtocolError` with one
    line naming the file (and line:column where known)."""
    if isinstance(text, (bytes, bytearray)):
        text = _decode(bytes(text), path)
    if len(text) > MAX_FILE_BYTES:
        raise ProtocolError(path, [f"{path}: {len(text)} characters; a protocol is expected to be at most {MAX_FILE_BYTES}"])
    loader = None
    try:
        loader = _ProtocolLoader(text)
        data = loader.get_single_data()
    except _Refused as exc:
        raise ProtocolError(path, [f"{_where(path, exc.mark)}: {exc.message}"]) from None
    except yaml.reader.ReaderError as exc:  # not a MarkedYAMLError: a character YAML does not allow
        before = text[: exc.position]
        line, col = before.count("\n") + 1, exc.position - (before.rfind("\n") + 1) + 1
        char = f"#x{exc.character:04x}" if isinstance(exc.character, int) else repr(exc.character)
        raise ProtocolError(
            path,
            [
                f"{path}:{line}:{col}: malformed YAML: character {char} is not allowed "
                "(control characters and NUL bytes cannot appear in YAML); expected text"
            ],
        ) from None
    except yaml.MarkedYAMLError as exc:
        problem = " ".join(p for p in (exc.context, exc.problem) if p) or str(exc)
        raise ProtocolError(path, [f"{_where(path, exc.problem_mark)}: malformed YAML: {_one_line(problem)}"]) from None
    except yaml.YAMLError as exc:
        raise ProtocolError(path, [f"{path}: malformed YAML: {_one_line(exc)}"]) from None
    except RecursionError:  # the bounds above should come first; never a traceback
        raise ProtocolError(path, [f"{path}: {_TOO_DEEP}"]) from None
    finally:
        if loader is not None:
            loader.dispose()
    if data is None:
        raise ProtocolError(
            path, [f"{path}: (top level): the file is empty; expected a mapping of protocol keys (name, domain, instructions, blocks)"]
        )
    if not isinstance(data, dict):
        raise ProtocolError(path, [f"{path}: (top level): expected a mapping of protocol keys, got {type(data).__name__}"])
    return data


def validate_protocol(data: dict, path: str | Path = "<protocol>") -> Protocol:
    """The protocol of parsed YAML data, or a `ProtocolError` with one line per problem."""
    if not isinstance(data, dict):
        raise ProtocolError(path, [f"{path}: (top level): expected a mapping of protocol keys, got {type(data).__name__}"])
    try:
        return Protocol.model_validate(data)
    except RecursionError:
        raise ProtocolError(path, [f"{path}: {_TOO_DEEP}"]) from None
    except ValidationError as exc:
        lines = []
        for err in exc.errors():
            msg = err["msg"].removeprefix("Value error, ")
            loc = key_path(err["loc"])
            if err["type"] == "value_error" and msg.startswith(PROBLEMS):
                lines += [f"{path}: {part}" for part in msg.removeprefix(PROBLEMS).splitlines()]
            else:
                lines.append(f"{path}: {loc}: {_one_line(msg)}{got(err)}")
        raise ProtocolError(path, lines) from None


def parse_protocol(text: str | bytes, path: str | Path = "<protocol>") -> Protocol:
    return validate_protocol(protocol_data(text, path), path)


def read_protocol_text(path: str | Path) -> str:
    """The text of a protocol file, or a `ProtocolError` saying in one line why it cannot be
    read (missing, a directory, no permission, too large, not UTF-8)."""
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise ProtocolError(p, [f"{p}: no such protocol file"]) from None
    except OSError as exc:
        raise ProtocolError(p, [f"{p}: cannot read protocol file ({exc.strerror or exc})"]) from None
    if stat.S_ISDIR(st.st_mode):
        raise ProtocolError(p, [f"{p}: cannot read protocol file (Is a directory); expected a YAML file"])
    if not stat.S_ISREG(st.st_mode):
        raise ProtocolError(p, [f"{p}: cannot read protocol file (not a regular file); expected a YAML file"])
    try:
        with open(p, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ProtocolError(p, [f"{p}: cannot read protocol file ({exc.strerror or exc})"]) from None
    if len(data) > MAX_FILE_BYTES:
        raise ProtocolError(p, [f"{p}: larger than {MAX_FILE_BYTES} bytes; a protocol is expected to be a few KB"])
    return _decode(data, p)


def load_protocol(path: str | Path) -> Protocol:
    p = Path(path)
    return parse_protocol(read_protocol_text(p), p)


SHIPPED_PACKAGE = "sessions.shipped_protocols"
"""Where the shipped protocols live once installed: the repository's top-level ``protocols/``
folder, mapped to this package by pyproject.toml (in a checkout's editable install too)."""


def shipped_protocols() -> dict[str, Path]:
    """Every shipped protocol, name -> file (``gridnav`` -> .../gridnav.yaml), by name.

    Read with importlib.resources, so it works wherever the package is installed; the
    package must lie on disk (not in a zip), since the commands read protocols as files."""
    root = resources.files(SHIPPED_PACKAGE)
    return {f.name.removesuffix(".yaml"): Path(str(f)) for f in sorted(root.iterdir(), key=lambda f: f.name) if f.name.endswith(".yaml")}


def shipped_protocol(name: str) -> Path:
    """The file of the shipped protocol ``name`` (``gridnav``), or a one-line `ProtocolError`
    listing the shipped names."""
    shipped = shipped_protocols()
    if name not in shipped:
        raise ProtocolError(name, [f"{name}: no such protocol file, and no shipped protocol of that name (shipped: {', '.join(shipped)})"])
    return shipped[name]


def resolve_protocol(text: str | Path) -> Path:
    """A protocol argument as a file: an existing path wins; otherwise a bare name (no folder,
    no .yaml/.yml suffix) is a shipped protocol's (`shipped_protocol`); anything else stays
    the path it names (reading it then says it does not exist)."""
    path = Path(text)
    if path.exists() or path.suffix.lower() in (".yaml", ".yml") or len(path.parts) != 1 or str(text) in ("", "."):
        return path
    return shipped_protocol(str(text))


def protocol_argument(text: str) -> str:
    """argparse ``type=`` of every protocol argument: a file or a shipped protocol's name."""
    import argparse

    try:
        return str(resolve_protocol(text))
    except ProtocolError as exc:
        raise argparse.ArgumentTypeError(exc.errors[0]) from None


def protocol_info(path: Path) -> dict:
    """A protocol's file name, domain, title and description (its first words when it has
    none), for ``ase-study protocols``; a file that does not validate gets its error."""
    try:
        p = load_protocol(path)
    except ProtocolError as exc:
        return {"name": path.stem, "domain": None, "title": None, "description": None, "error": exc.errors[0]}
    words = " ".join((p.description or p.instructions).split())
    return {"name": path.stem, "domain": p.domain, "title": p.title, "description": _first_words(words)}


def _first_words(text: str, limit: int = 100) -> str:
    return text if len(text) <= limit else text[: limit - 3].rsplit(" ", 1)[0] + "..."
