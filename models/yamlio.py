"""YAML loading as YAML 1.2's core schema says, bounded against hostile documents.

Plain PyYAML reads YAML 1.1: ``1e-4`` is a string, ``1:30`` is 90, ``1_000`` is 1000, ``010`` is 8 and
``yes`` is True.  The loader here resolves plain scalars with the YAML 1.2 core schema instead (null,
true/false, decimal/0o/0x integers, floats with ``.inf``/``.nan``; everything else is a string), refuses
a key given twice or a key that is not a plain value, and bounds what a document may cost: its size in
bytes, its nesting depth, and the number of nodes it expands to once aliases are followed (a "billion
laughs" document of a few hundred bytes would otherwise expand to gigabytes downstream).
"""
from __future__ import annotations

import re
from pathlib import Path

import yaml

from optigrip.models.errors import InputError

#: Largest problem file read, in bytes.  A 1000-vertex outline takes about 40 kB.
MAX_FILE_BYTES = 1_000_000
#: Deepest nesting of sequences and mappings (a problem file needs 4).
MAX_DEPTH = 64
#: Most nodes a document may expand to, counting every use of an alias in full.
MAX_NODES = 200_000
#: Longest integer literal, in digits (Python refuses to convert beyond 4300).
MAX_INT_DIGITS = 400

_INT_DEC = re.compile(r"[-+]?[0-9]+")
_INT_OCT = re.compile(r"0o[0-7]+")
_INT_HEX = re.compile(r"0x[0-9a-fA-F]+")
_FLOAT = re.compile(r"""[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
                    |[-+]?\.(?:inf|Inf|INF)
                    |\.(?:nan|NaN|NAN)""", re.X)
_TAG = "tag:yaml.org,2002:"


class _Loader(yaml.SafeLoader):
    """SafeLoader with the YAML 1.2 core schema, a nesting bound and mapping keys checked."""

    def compose_node(self, parent, index):
        self._depth = getattr(self, "_depth", 0) + 1
        try:
            if self._depth > MAX_DEPTH:
                raise yaml.composer.ComposerError(
                    None, None, f"nested deeper than {MAX_DEPTH} levels; a problem file needs a handful",
                    self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


# YAML 1.2 core schema (https://yaml.org/spec/1.2.2/#1032-tag-resolution), replacing YAML 1.1's resolvers
# (booleans yes/no/on/off, sexagesimal and underscore numbers, timestamps, merge keys, '=').
_Loader.yaml_implicit_resolvers = {}
_Loader.add_implicit_resolver(_TAG + "null", re.compile(r"^(?:~|null|Null|NULL|)$"), ["~", "n", "N", ""])
_Loader.add_implicit_resolver(_TAG + "bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
_Loader.add_implicit_resolver(_TAG + "int", re.compile(rf"^(?:{_INT_DEC.pattern}|{_INT_OCT.pattern}|"
                                                       rf"{_INT_HEX.pattern})$"), list("-+0123456789"))
_Loader.add_implicit_resolver(_TAG + "float", re.compile(rf"^(?:{_FLOAT.pattern})$", re.X), list("-+0123456789."))


def _problem(node, text: str) -> yaml.constructor.ConstructorError:
    return yaml.constructor.ConstructorError(None, None, text, node.start_mark)


def _construct_int(loader: _Loader, node: yaml.ScalarNode) -> int:
    text = loader.construct_scalar(node)
    if len(text) > MAX_INT_DIGITS:
        raise _problem(node, f"integer with more than {MAX_INT_DIGITS} digits")
    if _INT_OCT.fullmatch(text):
        return int(text[2:], 8)
    if _INT_HEX.fullmatch(text):
        return int(text[2:], 16)
    if _INT_DEC.fullmatch(text):
        return int(text, 10)  # YAML 1.2: 010 is ten, not eight
    raise _problem(node, f"not an integer: {text!r}")  # explicit !!int tag on something else


def _construct_float(loader: _Loader, node: yaml.ScalarNode) -> float:
    text = loader.construct_scalar(node)
    if not _FLOAT.fullmatch(text):
        raise _problem(node, f"not a number: {text!r}")  # explicit !!float tag on something else
    if _INT_DEC.fullmatch(text):  # "12" given an explicit !!float tag
        return float(int(text)) if len(text) <= MAX_INT_DIGITS else float("inf")
    lower = text.lower()
    if lower.endswith(".nan"):
        return float("nan")
    if lower.endswith(".inf"):
        return float("-inf") if text.startswith("-") else float("inf")
    return float(text)


def _construct_mapping(loader: _Loader, node: yaml.MappingNode, deep: bool = False):
    if not isinstance(node, yaml.MappingNode):
        raise _problem(node, "expected a mapping")
    seen, out = {}, {}
    for key_node, value_node in node.value:
        if not isinstance(key_node, yaml.ScalarNode):
            raise _problem(key_node, "a key must be a plain name or number, not a list or mapping")
        key = loader.construct_object(key_node, deep=deep)
        line = key_node.start_mark.line + 1
        if key in seen:
            raise _problem(key_node, f"key '{key}' is given twice (line {seen[key]} and line {line}); keep one")
        seen[key] = line
        out[key] = loader.construct_object(value_node, deep=deep)
    return out


_Loader.add_constructor(_TAG + "int", _construct_int)
_Loader.add_constructor(_TAG + "float", _construct_float)
_Loader.add_constructor(_TAG + "map", _construct_mapping)
for _tag in ("timestamp", "set", "omap", "pairs", "binary", "value", "merge"):  # not in the core schema
    _Loader.yaml_constructors.pop(_TAG + _tag, None)


def expanded_size(root: yaml.Node, limit: int = MAX_NODES) -> int:
    """Nodes in the document once every alias is replaced by a copy of its anchor.

    Each distinct node is sized once (aliases share the anchor's node object), so this is linear in
    the composed document; a node that contains itself raises :class:`InputError`.
    """
    sizes: dict[int, int] = {}
    open_: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:  # iterative post-order: no recursion on deep documents
        node, children_done = stack.pop()
        nid = id(node)
        if isinstance(node, yaml.ScalarNode):
            sizes[nid] = 1
            continue
        kids = [n for pair in node.value for n in pair] if isinstance(node, yaml.MappingNode) else node.value
        if children_done:
            open_.discard(nid)
            sizes[nid] = min(limit + 1, 1 + sum(sizes[id(k)] for k in kids))
            continue
        if nid in sizes:
            continue
        if nid in open_:
            raise InputError("an alias refers to a node that contains it (a recursive document)")
        open_.add(nid)
        stack.append((node, True))
        for k in kids:
            if id(k) in open_:
                raise InputError("an alias refers to a node that contains it (a recursive document)")
            if id(k) not in sizes:
                stack.append((k, False))
    return sizes[id(root)]


def _located(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
    problem = getattr(exc, "problem", None) or " ".join(str(exc).split())
    return f"malformed YAML{where}: {problem}"


def load_yaml_text(text: str, source: str = "<string>"):
    """Parse YAML (or JSON) text; malformed or oversized input raises :class:`InputError` naming ``source``."""
    if len(text) > MAX_FILE_BYTES:
        raise InputError(f"{len(text)} characters, more than the limit of {MAX_FILE_BYTES}; a problem file is "
                         "a few kB (simplify the outline if it has thousands of vertices)", file=source)
    try:
        loader = _Loader(text)
    except yaml.reader.ReaderError as exc:
        raise InputError(f"character #x{exc.character:04x} at position {exc.position} is not allowed in YAML; "
                         f"remove it, or write it as an escape in a double-quoted string (\"\\x{exc.character:02x}\")",
                         file=source) from None
    try:
        root = loader.get_single_node()
        if root is None:
            return None
        size = expanded_size(root)
        if size > MAX_NODES:
            raise InputError(f"expands to more than {MAX_NODES} values once its aliases (*name) are followed; "
                             "a problem file needs a few hundred — use fewer aliases")
        return loader.construct_document(root)
    except yaml.reader.ReaderError as exc:  # found later in a long stream
        raise InputError(f"character #x{exc.character:04x} at position {exc.position} is not allowed in YAML",
                         file=source) from None
    except yaml.YAMLError as exc:
        raise InputError(_located(exc), file=source) from None
    except InputError as err:
        raise err.located(file=source) from None
    finally:
        loader.dispose()


def load_yaml_file(path: str | Path):
    """Read and parse a YAML (or ``.json``) file; a missing, unreadable or oversized file raises :class:`InputError`."""
    p = Path(path)
    if not p.exists():
        raise InputError("no such file", file=str(path))
    if p.is_dir():
        raise InputError("is a directory, expected a YAML file", file=str(path))
    try:
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise InputError(f"{size} bytes, more than the limit of {MAX_FILE_BYTES}; a problem file is a few kB "
                             "(simplify the outline if it has thousands of vertices)", file=str(path))
        with p.open("rb") as fh:  # read at most the limit: a FIFO or a growing file has no trustworthy size
            raw = fh.read(MAX_FILE_BYTES + 1)
        text = raw.decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the file ({exc.__class__.__name__}: {exc})", file=str(path)) from None
    if p.suffix.lower() == ".json":
        # JSON is read as the YAML it nearly is, with every bound above; YAML refuses tab indentation, and a
        # raw tab in valid JSON can only be whitespace (RFC 8259 escapes control characters in strings)
        text = text.replace("\t", " ")
    return load_yaml_text(text, str(path))
