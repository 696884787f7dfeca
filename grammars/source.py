"""Reading grammar sources: hassil-format YAML templates and plain-text word lists.

A grammar source is a YAML file in Home Assistant's hassil intent format (``intents``,
``lists``, ``expansion_rules``; templates use hassil's syntax ``(a|b)``, ``[optional]``,
``{list:slot}``, ``<rule>``, ``(a;b)`` permutations) plus three small extensions:

* ``include: [common.yaml]`` merges another source of the same folder first;
* a list may be ``{vocab: places}``: its values come from the word list ``vocab/places.txt``
  (one name per line, synonyms separated by ``|``, the first being the canonical label);
* a list may be ``{open: place, heads: [suite, ...]}``: up to three free words followed by
  the last word of a value of list ``place`` or one of ``heads`` ("the physiotherapy suite").
  Templates using an open list are text-only: they are left out of the JSGF and phrases;
* ``vocatives: [wheelchair]``: words addressing the chair, ignored like fillers;
* a data block may say ``text_only: true``: its templates are parsed but left out of the
  recognizer outputs (rare paraphrases; this keeps the pocketsphinx grammar small).

Templates are parsed with hassil's own template parser, then converted into the small tree
below (``Word``, ``Seq``, ``Alt``, ``ListRef``, ``RuleRef``) that the three back ends (regex
parser, JSGF, phrase list) compile. Every error names the file, the line and what was expected.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from hassil.expression import (
    Alternative,
    Expression,
    Group,
    ListReference,
    Permutation,
    RuleReference,
    TextChunk,
)
from hassil.parse_expression import parse_sentence

from .normalize import surface_words

__all__ = [
    "GrammarError",
    "Word",
    "Seq",
    "Alt",
    "ListRef",
    "RuleRef",
    "Node",
    "ListValue",
    "ListDef",
    "Template",
    "GrammarSource",
    "read_source",
    "read_vocab",
    "package_dir",
]


class GrammarError(ValueError):
    """A grammar source, word list or label is malformed; the message names file and line."""


# --------------------------------------------------------------------------- tree


@dataclass(frozen=True)
class Word:
    """One spoken word, as the recognizer spells it (lower case, apostrophes kept)."""

    text: str


@dataclass(frozen=True)
class Seq:
    items: tuple[Node, ...]


@dataclass(frozen=True)
class Alt:
    """One of ``items``; ``optional`` adds the empty alternative."""

    items: tuple[Node, ...]
    optional: bool = False


@dataclass(frozen=True)
class ListRef:
    """``{list:slot}``: one value of list ``name`` whose output goes into slot ``slot``."""

    name: str
    slot: str


@dataclass(frozen=True)
class RuleRef:
    """``<rule>``: the body of expansion rule ``name``."""

    name: str


Node = Word | Seq | Alt | ListRef | RuleRef


@dataclass
class ListValue:
    """One way to say a list value: ``node`` is spoken, ``out`` goes into the slot."""

    node: Node
    out: str
    text: str  # the "in" template as written


@dataclass
class ListDef:
    name: str
    values: list[ListValue] = field(default_factory=list)
    open_head: str | None = None  # for {open: other_list}
    open_heads: tuple[str, ...] = ()  # extra last words allowed in an open list
    vocab: str | None = None  # for {vocab: name}
    where: str = ""  # file:line


@dataclass
class Template:
    intent: str
    node: Node
    slots: dict[str, str]
    text: str
    where: str  # file:line
    is_open: bool = False
    text_only: bool = False  # parsed, but left out of the JSGF and phrases


@dataclass
class GrammarSource:
    """Everything a mode's YAML (with its includes) defines."""

    mode: str
    templates: list[Template] = field(default_factory=list)
    lists: dict[str, ListDef] = field(default_factory=dict)
    rules: dict[str, Node] = field(default_factory=dict)
    rule_where: dict[str, str] = field(default_factory=dict)
    files: list[str] = field(default_factory=list)
    vocatives: tuple[str, ...] = ()  # words addressing the chair, ignored like fillers


# --------------------------------------------------------------------------- YAML with lines


class _LStr(str):
    line: int = 0


class _LDict(dict):
    line: int = 0


class _LList(list):
    line: int = 0


class _LineLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """A safe loader whose strings, dicts and lists remember their 1-based line."""


def _construct_str(loader: _LineLoader, node: yaml.Node) -> _LStr:
    s = _LStr(loader.construct_scalar(node))
    s.line = node.start_mark.line + 1
    return s


def _construct_map(loader: _LineLoader, node: yaml.MappingNode) -> _LDict:
    d = _LDict()
    d.line = node.start_mark.line + 1
    loader.flatten_mapping(node)
    for k_node, v_node in node.value:
        key = loader.construct_object(k_node, deep=True)
        if not isinstance(key, str):
            raise yaml.constructor.ConstructorError(
                None, None, f"key {key!r} must be a string (quote yes/no/on/off)", k_node.start_mark
            )
        if key in d:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", k_node.start_mark
            )
        d[key] = loader.construct_object(v_node, deep=True)
    return d


def _construct_seq(loader: _LineLoader, node: yaml.SequenceNode) -> _LList:
    lst = _LList(loader.construct_object(n, deep=True) for n in node.value)
    lst.line = node.start_mark.line + 1
    return lst


_LineLoader.add_constructor("tag:yaml.org,2002:str", _construct_str)
_LineLoader.add_constructor("tag:yaml.org,2002:map", _construct_map)
_LineLoader.add_constructor("tag:yaml.org,2002:seq", _construct_seq)


def load_yaml_with_lines(path: Path) -> Any:
    """Parse a YAML file; syntax errors become GrammarError with file and line."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise GrammarError(f"{path}: cannot read: {exc.strerror}") from exc
    try:
        return yaml.load(text, Loader=_LineLoader)  # noqa: S506 - SafeLoader subclass
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else 0
        raise GrammarError(f"{path}:{line}: YAML syntax error: {exc.problem}") from exc
    except yaml.YAMLError as exc:
        raise GrammarError(f"{path}: YAML error: {exc}") from exc


def _line(obj: Any, default: int = 0) -> int:
    return getattr(obj, "line", default)


# --------------------------------------------------------------------------- templates


def _convert(expr: Expression, where: str) -> Node | None:
    """hassil expression -> tree; None for an empty chunk."""
    if isinstance(expr, TextChunk):
        raw = expr.text
        for tok in raw.split():
            if tok.startswith("'"):
                raise GrammarError(
                    f"{where}: '{tok}' is glued to the word before it; write the full word "
                    "(e.g. 'is' for \"'s\") so recognizers can spell it"
                )
        words = surface_words(raw)
        if not words:
            return None
        if len(words) == 1:
            return Word(words[0])
        return Seq(tuple(Word(w) for w in words))
    if isinstance(expr, ListReference):
        if expr.is_inline_range:
            raise GrammarError(f"{where}: number ranges {{{expr.list_name}}} are not supported")
        return ListRef(expr.list_name, expr.slot_name)
    if isinstance(expr, RuleReference):
        return RuleRef(expr.rule_name)
    if isinstance(expr, Permutation):
        import itertools

        items = [n for n in (_convert(i, where) for i in expr.items) if n is not None]
        if len(items) > 4:
            raise GrammarError(f"{where}: permutations of more than 4 items are not supported")
        perms = tuple(Seq(tuple(p)) for p in itertools.permutations(items))
        return Alt(perms) if perms else None
    if isinstance(expr, Alternative):
        items = [_convert(i, where) for i in expr.items]
        optional = expr.is_optional or any(n is None for n in items)
        kept = tuple(n for n in items if n is not None)
        if not kept:
            return None
        return Alt(kept, optional)
    if isinstance(expr, Group):
        items = tuple(n for n in (_convert(i, where) for i in expr.items) if n is not None)
        if not items:
            return None
        if len(items) == 1:
            return items[0]
        return Seq(items)
    raise GrammarError(f"{where}: unsupported template element {type(expr).__name__}")


def parse_template(text: str, where: str) -> Node:
    """Parse one hassil template into the tree; GrammarError naming ``where`` if bad."""
    if not isinstance(text, str) or not text.strip():
        raise GrammarError(f"{where}: expected a non-empty template string, got {text!r}")
    try:
        sentence = parse_sentence(text)
    except Exception as exc:  # hassil raises ParseError and friends
        raise GrammarError(f"{where}: bad template {text!r}: {exc}") from exc
    node = _convert(sentence.expression, where)
    if node is None:
        raise GrammarError(f"{where}: template {text!r} says nothing")
    return node


# --------------------------------------------------------------------------- word lists

_LABEL_RE = re.compile(r"^[a-z][a-z' ]*[a-z]$|^[a-z]$")


def package_dir() -> Path:
    """The folder holding the grammar sources (this package)."""
    return Path(str(resources.files("tourguide.grammars")))


def check_label(name: str, where: str) -> str:
    """Validate and normalize one label (lower case, single spaces, hyphens to spaces)."""
    label = " ".join(name.lower().replace("\u2019", "'").replace("-", " ").split())
    if not _LABEL_RE.match(label):
        raise GrammarError(
            f"{where}: bad name {name!r}: expected letters, spaces and apostrophes only "
            "(spell numbers as words)"
        )
    return label


def read_vocab(path: Path, allow_lead: bool = False) -> list[tuple[str, list[str]]]:
    """A word list: ``[(canonical, [all spoken forms, canonical first]), ...]``.

    ``allow_lead``: names may start with ``^`` (fillers that count only at the start).
    """
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise GrammarError(f"{path}: cannot read word list: {exc.strerror}") from exc
    entries: list[tuple[str, list[str]]] = []
    seen: dict[str, int] = {}
    for lineno, line in enumerate(text.splitlines(), start=1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        forms = []
        for part in line.split("|"):
            if not part.strip():
                raise GrammarError(f"{path}:{lineno}: empty name between '|' separators")
            part = part.strip()
            if allow_lead and part.startswith("^"):
                forms.append("^" + check_label(part[1:], f"{path}:{lineno}"))
            else:
                forms.append(check_label(part, f"{path}:{lineno}"))
        for form in forms:
            if form in seen:
                raise GrammarError(
                    f"{path}:{lineno}: {form!r} is already listed on line {seen[form]}"
                )
            seen[form] = lineno
        entries.append((forms[0], forms))
    if not entries:
        raise GrammarError(f"{path}: word list is empty")
    return entries


def _vocab_values(entries: list[tuple[str, list[str]]]) -> list[ListValue]:
    values = []
    for canonical, forms in entries:
        for form in forms:
            node: Node = Seq(tuple(Word(w) for w in form.split()))
            if len(form.split()) == 1:
                node = Word(form)
            values.append(ListValue(node, canonical, form))
    return values


# --------------------------------------------------------------------------- YAML source

_TOP_KEYS = {"language", "include", "intents", "lists", "expansion_rules", "vocatives"}
_DATA_KEYS = {"sentences", "slots", "text_only"}


def _expect_map(obj: Any, where: str, what: str) -> dict:
    if not isinstance(obj, dict):
        raise GrammarError(f"{where}: {what} must be a mapping, got {type(obj).__name__}")
    return obj


def _expect_list(obj: Any, where: str, what: str) -> list:
    if not isinstance(obj, list):
        raise GrammarError(f"{where}: {what} must be a list, got {type(obj).__name__}")
    return obj


def _read_file(
    path: Path, src: GrammarSource, vocab_dir: Path, seen: set[Path], order: list[str]
) -> None:
    path = path.resolve()
    if path in seen:
        return
    seen.add(path)
    data = load_yaml_with_lines(path)
    where0 = f"{path}:1"
    data = _expect_map(data, where0, "a grammar file")
    for key in data:
        if key not in _TOP_KEYS:
            raise GrammarError(
                f"{path}:{_line(key, 1)}: unknown key {key!r} "
                f"(expected one of {', '.join(sorted(_TOP_KEYS))})"
            )
    for inc in _expect_list(
        data.get("include", []), f"{path}:{_line(data.get('include'))}", "include"
    ):
        if not isinstance(inc, str):
            raise GrammarError(f"{path}:{_line(inc)}: include entries must be file names")
        inc_path = path.parent / inc
        if not inc_path.exists():
            raise GrammarError(f"{path}:{_line(inc)}: included file {inc!r} does not exist")
        _read_file(inc_path, src, vocab_dir, seen, order)
    src.files.append(str(path))

    voc = data.get("vocatives", [])
    if not isinstance(voc, list) or not all(isinstance(v, str) for v in voc):
        raise GrammarError(f"{path}:{_line(voc, 1)}: 'vocatives' must be a list of words")
    src.vocatives += tuple(check_label(v, f"{path}:{_line(v, 1)}") for v in voc)

    rules = data.get("expansion_rules") or {}
    rules = _expect_map(rules, f"{path}:{_line(rules, 1)}", "expansion_rules")
    for name, body in rules.items():
        where = f"{path}:{_line(body, _line(name))}"
        src.rules[name] = parse_template(body, where)
        src.rule_where[name] = where

    lists = data.get("lists") or {}
    lists = _expect_map(lists, f"{path}:{_line(lists, 1)}", "lists")
    for name, body in lists.items():
        where = f"{path}:{_line(body, _line(name))}"
        body = _expect_map(body, where, f"list {name!r}")
        kinds = [k for k in ("values", "vocab", "open") if k in body]
        extra = set(body) - {"values", "vocab", "open", "heads"}
        if "heads" in body and "open" not in body:
            extra.add("heads")
        if len(kinds) != 1 or extra:
            raise GrammarError(
                f"{where}: list {name!r} needs exactly one of 'values', 'vocab' or 'open'"
                + (f" (unknown keys: {', '.join(sorted(extra))})" if extra else "")
            )
        ldef = ListDef(name=name, where=where)
        if "values" in body:
            for item in _expect_list(body["values"], where, f"list {name!r} values"):
                iw = f"{path}:{_line(item, _line(body['values']))}"
                if isinstance(item, str):
                    ldef.values.append(ListValue(parse_template(item, iw), item, item))
                elif isinstance(item, dict) and set(item) == {"in", "out"}:
                    out = item["out"]
                    if not isinstance(out, str):
                        raise GrammarError(f"{iw}: list value 'out' must be a string")
                    ldef.values.append(ListValue(parse_template(item["in"], iw), out, item["in"]))
                else:
                    raise GrammarError(
                        f"{iw}: list {name!r}: a value is a string or a mapping with "
                        "exactly 'in' and 'out'"
                    )
            if not ldef.values:
                raise GrammarError(f"{where}: list {name!r} has no values")
        elif "vocab" in body:
            vname = body["vocab"]
            if not isinstance(vname, str) or not re.fullmatch(r"[a-z_]+", vname):
                raise GrammarError(f"{where}: list {name!r}: 'vocab' must be a word list name")
            ldef.vocab = vname
            ldef.values = _vocab_values(read_vocab(vocab_dir / f"{vname}.txt"))
        else:
            head = body["open"]
            if not isinstance(head, str):
                raise GrammarError(f"{where}: list {name!r}: 'open' must name another list")
            ldef.open_head = head
            heads = body.get("heads", [])
            if not isinstance(heads, list) or not all(isinstance(h, str) for h in heads):
                raise GrammarError(f"{where}: list {name!r}: 'heads' must be a list of words")
            ldef.open_heads = tuple(check_label(h, where) for h in heads)
        src.lists[name] = ldef

    intents = data.get("intents") or {}
    intents = _expect_map(intents, f"{path}:{_line(intents, 1)}", "intents")
    for intent, body in intents.items():
        iw = f"{path}:{_line(body, _line(intent))}"
        body = _expect_map(body, iw, f"intent {intent!r}")
        if set(body) != {"data"}:
            raise GrammarError(f"{iw}: intent {intent!r} must have exactly the key 'data'")
        for block in _expect_list(body["data"], iw, f"intent {intent!r} data"):
            bw = f"{path}:{_line(block, _line(body['data']))}"
            block = _expect_map(block, bw, "an intent data block")
            unknown = set(block) - _DATA_KEYS
            if unknown or "sentences" not in block:
                raise GrammarError(
                    f"{bw}: intent {intent!r} data block: expected 'sentences' and optional "
                    f"'slots', 'text_only'"
                    + (f", got unknown {', '.join(sorted(unknown))}" if unknown else "")
                )
            slots = block.get("slots") or {}
            slots = _expect_map(slots, bw, "slots")
            fixed: dict[str, str] = {}
            for k, v in slots.items():
                if not isinstance(v, str):
                    raise GrammarError(
                        f"{path}:{_line(k, _line(block))}: slot {k!r} must be a string "
                        f"(quote yes/no values), got {type(v).__name__}"
                    )
                fixed[str(k)] = v
            text_only = block.get("text_only", False)
            if not isinstance(text_only, bool):
                raise GrammarError(f"{bw}: 'text_only' must be true or false")
            for sent in _expect_list(block["sentences"], bw, "sentences"):
                sw = f"{path}:{_line(sent, _line(block))}"
                node = parse_template(sent, sw)
                src.templates.append(
                    Template(intent, node, fixed, str(sent), sw, text_only=text_only)
                )
                if intent not in order:
                    order.append(intent)


def read_source(
    mode: str, vocab_dir: Path | None = None, grammar_dir: Path | None = None
) -> GrammarSource:
    """Read ``<grammar_dir>/<mode>.yaml`` (and its includes) and check every reference."""
    gdir = grammar_dir or package_dir()
    vdir = vocab_dir or gdir / "vocab"
    path = gdir / f"{mode}.yaml"
    if not re.fullmatch(r"[a-z_]+", mode) or not path.exists():
        known = sorted(p.stem for p in gdir.glob("*.yaml") if p.stem not in ("common",))
        raise GrammarError(f"unknown grammar mode {mode!r} (known: {', '.join(known)})")
    src = GrammarSource(mode=mode)
    _read_file(path, src, Path(vdir), set(), [])
    _check_references(src)
    return src


def _refs(node: Node):
    if isinstance(node, (ListRef, RuleRef)):
        yield node
    elif isinstance(node, (Seq, Alt)):
        for item in node.items:
            yield from _refs(item)


def _check_references(src: GrammarSource) -> None:
    for ldef in src.lists.values():
        if ldef.open_head is not None:
            head = src.lists.get(ldef.open_head)
            if head is None or head.open_head is not None:
                raise GrammarError(
                    f"{ldef.where}: open list {ldef.name!r} needs a closed list {ldef.open_head!r}"
                )
        for value in ldef.values:
            for ref in _refs(value.node):
                if isinstance(ref, ListRef):
                    raise GrammarError(f"{ldef.where}: list values cannot reference lists")
                if ref.name not in src.rules:
                    raise GrammarError(f"{ldef.where}: unknown expansion rule <{ref.name}>")
    for name, body in src.rules.items():
        _check_node(body, src, src.rule_where[name], (name,))
    for tpl in src.templates:
        tpl.is_open = _check_node(tpl.node, src, tpl.where, ())


def _check_node(node: Node, src: GrammarSource, where: str, stack: tuple[str, ...]) -> bool:
    """Check references; True when the node (transitively) uses an open list."""
    is_open = False
    for ref in _refs(node):
        if isinstance(ref, ListRef):
            if ref.name not in src.lists:
                raise GrammarError(
                    f"{where}: unknown list {{{ref.name}}} (defined: {', '.join(sorted(src.lists))})"
                )
            is_open |= src.lists[ref.name].open_head is not None
        else:
            if ref.name not in src.rules:
                raise GrammarError(
                    f"{where}: unknown expansion rule <{ref.name}> "
                    f"(defined: {', '.join(sorted(src.rules))})"
                )
            if ref.name in stack:
                raise GrammarError(f"{where}: expansion rule <{ref.name}> refers to itself")
            is_open |= _check_node(src.rules[ref.name], src, where, stack + (ref.name,))
    return is_open
