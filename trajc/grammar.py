"""A small declarative grammar for YAML documents: one declaration both loads a YAML node tree
(strictly, with file:line:col errors) and emits the JSON Schema of what it accepts.

Loaded values are `Node`s: the value plus the `Span` it was written at, so that later stages can
point at the line that caused a problem. Leaves are `Quantity` (SI float + unit family) or str.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import yaml

from trajc import slips
from trajc.errors import Span, TaskError, did_you_mean

#: unit families → {unit: factor to SI}. A plain number is SI in every family.
UNITS: Mapping[str, Mapping[str, float]] = {
    "angle": {"rad": 1.0, "deg": math.pi / 180},
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2},
    "time": {"s": 1.0, "ms": 1e-3},
    "frequency": {"Hz": 1.0, "kHz": 1e3},
    "angular_velocity": {"rad/s": 1.0, "deg/s": math.pi / 180},
    "linear_velocity": {"m/s": 1.0, "mm/s": 1e-3},
    "angular_acceleration": {"rad/s^2": 1.0, "deg/s^2": math.pi / 180},
    "linear_acceleration": {"m/s^2": 1.0, "mm/s^2": 1e-3},
    "angular_jerk": {"rad/s^3": 1.0, "deg/s^3": math.pi / 180},
    "linear_jerk": {"m/s^3": 1.0, "mm/s^3": 1e-3},
}
#: superscripts people write in units (rad/s², as trajc's own docs print them) → the
#: spelling UNITS and trajc's messages use (rad/s^2)
_SUPERSCRIPTS = {"²": "^2", "³": "^3"}
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_QUANTITY = re.compile(rf"^\s*({_NUMBER})\s*([A-Za-z][A-Za-z/^0-9²³]*)\s*$")


def _canonical_unit(text: str) -> str:
    for superscript, caret in _SUPERSCRIPTS.items():
        text = text.replace(superscript, caret)
    return text


def _spellings(unit: str) -> list[str]:
    """A unit as UNITS spells it, and with superscripts where it has powers."""
    written = unit
    for superscript, caret in _SUPERSCRIPTS.items():
        written = written.replace(caret, superscript)
    return [unit] if written == unit else [unit, written]


@dataclass(frozen=True, slots=True)
class Quantity:
    """value in SI; family: the unit family written ("angle", ...), None for a plain number."""

    value: float
    family: str | None


@dataclass(frozen=True, slots=True)
class Node:
    value: Any
    span: Span


def span_of(node: yaml.Node, file: str) -> Span:
    return Span(file, node.start_mark.line + 1, node.start_mark.column + 1)


class Decl:
    """A grammar declaration: `load` a YAML node, or describe itself as JSON Schema."""

    doc: str = ""

    def load(self, node: yaml.Node, file: str, key: str = "") -> Node:
        """The node's value; `key`, the mapping key it was written under, names it in errors."""
        raise NotImplementedError

    def schema(self) -> dict[str, Any]:
        raise NotImplementedError

    def _describe(self, schema: dict[str, Any]) -> dict[str, Any]:
        return {"description": self.doc, **schema} if self.doc else schema


@dataclass(frozen=True)
class Number(Decl):
    """A finite number, plain (SI) or a string with a unit of one of `families`."""

    families: tuple[str, ...] = ()
    minimum: float | None = None
    exclusive_minimum: float | None = None
    maximum: float | None = None
    doc: str = ""

    def load(self, node: yaml.Node, file: str, key: str = "") -> Node:
        span = span_of(node, file)
        q = self._quantity(node, span, key)
        if not math.isfinite(q.value):
            raise TaskError(span, _named(key, f"{_short(node.value)!r} is not a finite number"))
        if self.minimum is not None and q.value < self.minimum:
            raise TaskError(span, _named(key, f"{node.value} must be ≥ {self.minimum}"))
        if self.exclusive_minimum is not None and q.value <= self.exclusive_minimum:
            raise TaskError(span, _named(key, f"{node.value} must be > {self.exclusive_minimum}"))
        if self.maximum is not None and q.value > self.maximum:
            raise TaskError(span, _named(key, f"{node.value} must be ≤ {self.maximum}"))
        if self.is_angle and q.family is None:
            slips.check_turn(q.value, span, key)
        return Node(q, span)

    @property
    def is_angle(self) -> bool:
        """An angle and nothing else (not a joint position, which may be a length)."""
        return self.families == ("angle",)

    def _quantity(self, node: yaml.Node, span: Span, key: str) -> Quantity:
        if not isinstance(node, yaml.ScalarNode):
            raise TaskError(span, _named(key, f"expected a number, got {_kind(node)}"))
        if node.tag in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float"):
            return Quantity(_float(yaml.safe_load(node.value)), None)
        plain = _spelled_number(node.value) if node.tag == "tag:yaml.org,2002:str" else None
        if plain is not None:
            return Quantity(plain, None)
        match = _QUANTITY.match(node.value) if node.tag == "tag:yaml.org,2002:str" else None
        if match and self.families:
            for family in self.families:
                factor = UNITS[family].get(_canonical_unit(match.group(2)))
                if factor is not None:
                    return Quantity(float(match.group(1)) * factor, family)
        raise TaskError(span, _named(key, f"expected {self._expected()}, got {_kind(node)}"))

    def _expected(self) -> str:
        units = [u for f in self.families for u in UNITS[f]]
        return f"a number or a string with a unit ({', '.join(units)})" if units else "a number"

    def schema(self) -> dict[str, Any]:
        # finite bounds make the schema reject .inf, as the parser does
        number: dict[str, Any] = {"type": "number"}
        lowest, highest = -sys.float_info.max, sys.float_info.max
        if self.is_angle:  # a plain angle beyond a turn is a slip for degrees (trajc.slips)
            lowest, highest = -slips.TURN_RAD, slips.TURN_RAD
        for key, value in (
            ("minimum", max(self.minimum, lowest) if self.minimum is not None else lowest),
            ("exclusiveMinimum", self.exclusive_minimum),
            ("maximum", min(self.maximum, highest) if self.maximum is not None else highest),
        ):
            if value is not None:
                number[key] = value
        # PyYAML (YAML 1.1) reads 1e-9 as a string: the parser takes it as a number, and so
        # does the schema (a unit is optional in the string form)
        units = "|".join(
            re.escape(w) for f in self.families for u in UNITS[f] for w in _spellings(u)
        )
        unit = rf"({units})?" if units else ""
        text = {"type": "string", "pattern": rf"^\s*{_NUMBER}\s*{unit}\s*$"}
        return self._describe({"anyOf": [number, text]})


@dataclass(frozen=True)
class Text(Decl):
    """A string, optionally one of `choices`."""

    choices: tuple[str, ...] = ()
    doc: str = ""
    path: bool = False  # a file path: no NUL byte, which no file system allows

    def load(self, node: yaml.Node, file: str, key: str = "") -> Node:
        span = span_of(node, file)
        if not isinstance(node, yaml.ScalarNode) or node.tag != "tag:yaml.org,2002:str":
            expected = f"one of {', '.join(self.choices)}" if self.choices else "a string"
            raise TaskError(span, _named(key, f"expected {expected}, got {_kind(node)}"))
        if self.path and "\0" in node.value:
            raise TaskError(span, _named(key, "a file path cannot hold a NUL byte (\\0)"))
        if self.choices and node.value not in self.choices:
            near = did_you_mean(node.value, self.choices)
            choices = ", ".join(self.choices)
            raise TaskError(span, _named(key, f"{node.value!r} is not one of {choices}"), near)
        return Node(node.value, span)

    def schema(self) -> dict[str, Any]:
        if self.choices:
            return self._describe({"type": "string", "enum": list(self.choices)})
        if self.path:
            return self._describe({"type": "string", "pattern": "^[^\\x00]*$"})
        return self._describe({"type": "string"})


@dataclass(frozen=True)
class Switch(Decl):
    """on/off (YAML 1.1 also reads true/false, yes/no as booleans). Loads to bool."""

    doc: str = ""

    def load(self, node: yaml.Node, file: str, key: str = "") -> Node:
        span = span_of(node, file)
        if isinstance(node, yaml.ScalarNode):
            if node.tag == "tag:yaml.org,2002:bool":
                return Node(bool(yaml.safe_load(node.value)), span)
            if node.value in ("on", "off"):
                return Node(node.value == "on", span)
        raise TaskError(span, _named(key, f"expected on or off, got {_kind(node)}"))

    def schema(self) -> dict[str, Any]:
        return self._describe({"anyOf": [{"type": "boolean"}, {"enum": ["on", "off"]}]})


@dataclass(frozen=True)
class ListOf(Decl):
    item: Decl
    min_items: int = 0
    max_items: int | None = None
    doc: str = ""

    def load(self, node: yaml.Node, file: str, key: str = "") -> Node:
        span = span_of(node, file)
        if not isinstance(node, yaml.SequenceNode):
            raise TaskError(span, _named(key, f"expected a list, got {_kind(node)}"))
        if len(node.value) < self.min_items:
            raise TaskError(span, _named(key, f"expected at least {_entries(self.min_items)}"))
        if self.max_items is not None and len(node.value) > self.max_items:
            raise TaskError(span, _named(key, f"expected at most {_entries(self.max_items)}"))
        return Node([self.item.load(n, file, key) for n in node.value], span)

    def schema(self) -> dict[str, Any]:
        out: dict[str, Any] = {"type": "array", "items": self.item.schema()}
        if self.min_items:
            out["minItems"] = self.min_items
        if self.max_items is not None:
            out["maxItems"] = self.max_items
        return self._describe(out)


@dataclass(frozen=True)
class MapOf(Decl):
    """A map from names (checked where they are known, e.g. against the robot's joints) to
    values of one declaration. Loads to Node(dict[str, Node])."""

    item: Decl
    doc: str = ""

    def load(self, node: yaml.Node, file: str, key: str = "") -> Node:
        span = span_of(node, file)
        if not isinstance(node, yaml.MappingNode):
            raise TaskError(span, _named(key, f"expected a map by name, got {_kind(node)}"))
        out: dict[str, Node] = {}
        for key_node, value_node in node.value:
            name = str(key_node.value)
            if name in out:
                raise TaskError(span_of(key_node, file), f"duplicate key {name!r}")
            out[name] = self.item.load(value_node, file, name)
        return Node(out, span)

    def schema(self) -> dict[str, Any]:
        return self._describe({"type": "object", "additionalProperties": self.item.schema()})


@dataclass(frozen=True)
class Record(Decl):
    """A mapping with a fixed set of keys; unknown keys are errors naming the nearest key."""

    fields: Mapping[str, Decl] = field(default_factory=dict)
    required: tuple[str, ...] = ()
    exclusive: tuple[tuple[str, str], ...] = ()
    one_of: tuple[tuple[str, ...], ...] = ()  # from each group, at least one key is given
    doc: str = ""

    def load(self, node: yaml.Node, file: str, key: str = "") -> Node:
        span = span_of(node, file)
        if not isinstance(node, yaml.MappingNode):
            raise TaskError(span, _named(key, f"expected a mapping, got {_kind(node)}"))
        out: dict[str, Node] = {}
        for key_node, value_node in node.value:
            key_span = span_of(key_node, file)
            name = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
            if not isinstance(name, str) or name not in self.fields:
                near = did_you_mean(str(name), tuple(self.fields))
                raise TaskError(key_span, f"unknown key {name!r}", near or self._valid())
            if name in out:
                raise TaskError(key_span, f"duplicate key {name!r}")
            out[name] = self.fields[name].load(value_node, file, name)
        for name in self.required:
            if name not in out:
                raise TaskError(span, f"missing required key {name!r}")
        for a, b in self.exclusive:
            if a in out and b in out:
                raise TaskError(out[b].span, f"give either {a!r} or {b!r}, not both")
        for group in self.one_of:
            if not any(k in out for k in group):
                raise TaskError(span, f"missing {' or '.join(repr(k) for k in group)}")
        return Node(out, span)

    def _valid(self) -> str:
        return "valid keys: " + ", ".join(self.fields)

    def schema(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "type": "object",
            "properties": {k: d.schema() for k, d in self.fields.items()},
            "additionalProperties": False,
        }
        if self.required:
            out["required"] = list(self.required)
        if self.exclusive:
            out["not"] = {"anyOf": [{"required": list(pair)} for pair in self.exclusive]}
        if self.one_of:
            groups = [{"anyOf": [{"required": [k]} for k in group]} for group in self.one_of]
            out["allOf"] = groups
        return self._describe(out)


@dataclass(frozen=True)
class PerJoint(Decl):
    """One value for every joint, a list in chain order, or a map by joint name.

    Loads to Node(value) where value is a Node (all joints), list[Node] or dict[str, Node]."""

    item: Decl = field(default_factory=Number)
    allow_scalar: bool = True
    doc: str = ""

    def load(self, node: yaml.Node, file: str, key: str = "") -> Node:
        span = span_of(node, file)
        if isinstance(node, yaml.SequenceNode):
            return Node([self.item.load(n, file, key) for n in node.value], span)
        if isinstance(node, yaml.MappingNode):
            out: dict[str, Node] = {}
            for key_node, value_node in node.value:
                out[str(key_node.value)] = self.item.load(value_node, file, key)
            return Node(out, span)
        if not self.allow_scalar:
            message = "expected a list in chain order or a map by joint name"
            raise TaskError(span, _named(key, message))
        return Node(self.item.load(node, file, key), span)

    def schema(self) -> dict[str, Any]:
        item = self.item.schema()
        forms: list[dict[str, Any]] = [
            {"type": "array", "items": item},
            {"type": "object", "additionalProperties": item},
        ]
        if self.allow_scalar:
            forms.insert(0, item)
        return self._describe({"anyOf": forms})


def _spelled_number(text: str) -> float | None:
    """A number YAML 1.1 leaves as a string but YAML 1.2 or Python reads as a float: `1e-9`,
    `1E3`, `1_000.5`, `+.5e+2`; None for anything else."""
    try:
        return float(text)
    except ValueError:
        return None


def _float(value: float) -> float:
    """An int too large for a float is infinite (and rejected as such), not an OverflowError."""
    try:
        return float(value)
    except OverflowError:
        return math.inf


#: deepest nesting of mappings and lists a task file may have (the grammar needs 6 levels)
MAX_DEPTH = 64


class _TooDeep(Exception):
    def __init__(self, mark: yaml.Mark) -> None:
        super().__init__(mark)
        self.mark = mark


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing nesting deeper than MAX_DEPTH: it composes nodes
    recursively, and a thousand levels of `[[[…]]]` would end in a RecursionError."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self.depth = 0

    def compose_node(self, parent: yaml.Node | None, index: object) -> yaml.Node:
        if self.depth >= MAX_DEPTH:
            raise _TooDeep(self.peek_event().start_mark)
        self.depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1


def _compose_libyaml(text: str) -> tuple[bool, yaml.Node | None]:
    """Whether libyaml decided, and the node tree PyYAML's own loader gives (`_Loader`;
    None for an empty document), composed by libyaml where this PyYAML has it: 0.5 ms
    for a task file that the pure-Python scanner takes 9 ms over (the compile's parse, at
    every `trajc` run's start). Undecided (False) where there is no libyaml, a character
    the Python reader refuses, nesting past MAX_DEPTH (libyaml composes recursively in C,
    with no recursion limit: depth is counted on its events first), or any error
    (`compose` then runs the Python loader, so every message and position is the one it
    gives). The trees agree: the tags are resolved by the same Python resolver, and the
    marks carry the same line and column (a plain scalar's style is '' for None)."""
    if not getattr(yaml, "__with_libyaml__", False) or _NON_PRINTABLE.search(text):
        return False, None
    try:
        events = yaml.CSafeLoader(text)
        try:
            depth = 0
            while (event := events.get_event()) is not None:
                if isinstance(event, yaml.CollectionStartEvent):
                    depth += 1
                    if depth > MAX_DEPTH:
                        return False, None
                elif isinstance(event, yaml.CollectionEndEvent):
                    depth -= 1
        finally:
            events.dispose()
        loader = yaml.CSafeLoader(text)
        try:
            return True, loader.get_single_node()
        finally:
            loader.dispose()
    except yaml.YAMLError:
        return False, None


#: the characters PyYAML's Python reader refuses (`yaml.reader.Reader.NON_PRINTABLE`)
_NON_PRINTABLE = yaml.reader.Reader.NON_PRINTABLE


def compose(text: str, file: str) -> yaml.Node:
    """Parse YAML text to a node tree; syntax errors become TaskError with the position."""
    decided, node = _compose_libyaml(text)
    try:
        if not decided:
            node = yaml.compose(text, Loader=_Loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        span = Span(file, mark.line + 1, mark.column + 1) if mark else Span(file)
        raise TaskError(span, f"invalid YAML: {exc.problem or exc.context}") from None
    except yaml.reader.ReaderError as exc:  # a character YAML does not allow, at a position
        line = text.count("\n", 0, exc.position) + 1
        col = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        code = exc.character if isinstance(exc.character, int) else ord(exc.character)
        message = f"unacceptable character #x{code:04x}: {exc.reason}"
        raise TaskError(Span(file, line, col), f"invalid YAML: {message}") from None
    except yaml.YAMLError as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise TaskError(Span(file), f"invalid YAML: {first}") from None
    except _TooDeep as exc:
        span = Span(file, exc.mark.line + 1, exc.mark.column + 1)
        raise TaskError(
            span,
            f"nested deeper than {MAX_DEPTH} levels",
            "a task file needs a handful; is this file generated?",
        ) from None
    if node is None:
        raise TaskError(Span(file, 1, 1), "the file is empty")
    return node


def _short(text: str, most: int = 24) -> str:
    """`text` as written, cut short (a 400-digit number need not be shown in full)."""
    return text if len(text) <= most else f"{text[: most - 1]}…"


def _entries(n: int) -> str:
    return "1 entry" if n == 1 else f"{n} entries"


def _named(key: str, message: str) -> str:
    """`message` about the value written under `key` (none at the top of the document)."""
    return f"{key}: {message}" if key else message


def _kind(node: yaml.Node) -> str:
    """What a node is, for a message: a scalar quoted, cut short (a CSV given as the task,
    `trajc check task.csv`, is one scalar: all 2.3 MB of it had been quoted on one line)."""
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    return repr(_short(node.value, 60))
