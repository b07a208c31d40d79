"""A fast reader for CPF files in the canonical layout, the one Orocos and we write.

lxml builds a tree and then each element costs a Python object; for a file of 10,000 doubles
that walk takes longer than the parse.  This scanner splits the canonical layout into elements
with one ``findall`` of one regular expression instead, and only builds the properties in Python.
It accepts only a strict subset of XML it can check itself (fixed attribute order, no entities
but the five predefined ones and character references, no CDATA, no ``\\r``, no unknown tags,
nothing between the elements but white space and comments) and gives up, returning None, on
anything else *and on every error*: the lxml reader then reads the file again and is the one
that decides what the file means and how a problem is reported.
So the scanner may only ever be faster, never different; tests compare the two on every file
they read.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from itertools import accumulate
from operator import itemgetter, methodcaller
from typing import Any

from deployer.errors import ConfigError, SourceLocation
from deployer.interface.properties import BAG_TYPE, Property, PropertyBag
from deployer.marshalling.reading import SIMPLE_TYPES, simple_property

_INVALID = "\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff"
# (``*+`` and ``++`` below are possessive repeats: the engine keeps no backtracking state)
_ATTR = f'[^"<\t\n\r{_INVALID}]'
_TEXT = f"[^<\r{_INVALID}]*+"
_COMMENT = f"<!--(?:[^-\r{_INVALID}]|-(?!-))*+-->"

_HEAD = re.compile(
    "\ufeff?"
    '(?:<\\?xml version="1\\.[0-9]"(?: encoding="(?P<encoding>[A-Za-z0-9._-]+)")?'
    '(?: standalone="(?:yes|no)")? ?\\?>)?'
    f"(?:[ \t\n]+|{_COMMENT})*"
    '(?:<!DOCTYPE properties(?: SYSTEM "[^"<&\t\n\r]*")? ?>)?'
    f"(?:[ \t\n]+|{_COMMENT})*"
    "<properties>[ \t\n]*"
)
# Each token is one element and the white space after it.  ``findall`` returns, per token, the
# groups below; which alternative matched is told by a group that is never empty when it did
# (hence ``++`` for the type attributes: an empty type goes to the lxml reader).  Every group
# costs each token a tuple slot, so there are as few as the layout needs: ``</properties>`` and
# what may follow it are checked apart (``_TAIL``), and a comment is told by having no group.


def _token(after: str) -> re.Pattern[str]:
    return re.compile(
        "(<(?:"
        f'simple(?: name="({_ATTR}*+)")? type="({_ATTR}++)">'
        f"(?:<description>({_TEXT})</description>)?<value>({_TEXT})</value></simple>"
        f'|struct(?: name="({_ATTR}*+)")? type="({_ATTR}++)">'
        f"|(d)escription>({_TEXT})</description>"
        "|(/)struct>"
        f"|{_COMMENT[1:]}"
        f"){after})"
    )


_TOKEN = _token("[ \t\n]*+")
# The canonical layout proper, one element per line: then each token's line is the previous
# one's plus one, with no counting at all.
_LINE = _token("[ \t]*+\n[ \t]*+")
_END = "</properties>"
_TAIL = re.compile(f"(?:[ \t\n]+|{_COMMENT})*")
# What may follow ``&``: a predefined entity, or a character reference of at most 7 significant
# digits (more is out of range for certain, and int() refuses very long digit strings).  Anything
# else, a bare ``&`` included, matches the last alternative and sends the file to lxml.
_REFERENCE = re.compile("&(?:(amp|lt|gt|quot|apos)|#0*+([0-9]{1,7})|#x0*+([0-9a-fA-F]{1,6}));|&")
_PREDEFINED = {"amp": "&", "lt": "<", "gt": ">", "quot": '"', "apos": "'"}
# A reference may stand for any character XML allows, a tab or line break included, but no other
_UNREFERABLE = re.compile(f"[{_INVALID}\ud800-\udfff]")


class _NotCanonicalError(Exception):
    """Not the canonical layout, or not valid: let the lxml reader have it."""


def _character(match: re.Match[str]) -> str:
    name, decimal, hexadecimal = match.groups()
    if name:
        return _PREDEFINED[name]
    if decimal:
        code = int(decimal)
    elif hexadecimal:
        code = int(hexadecimal, 16)
    else:
        raise _NotCanonicalError  # not a reference lxml would resolve: let it tell what is wrong
    if code > 0x10FFFF or _UNREFERABLE.match(character := chr(code)):
        raise _NotCanonicalError
    return character


def _decode(text: str) -> str:
    return _REFERENCE.sub(_character, text) if "&" in text else text


def _decoded(token: tuple[str, ...]) -> tuple[str, ...]:
    """The token with the references in its names, types and texts resolved, as lxml resolves them."""
    return (token[0], *map(_decode, token[1:])) if "&" in token[0] else token


class _Level:
    __slots__ = ("description", "items", "line", "name", "type")

    def __init__(self, name: str, type_string: str, line: int) -> None:
        self.name = name
        self.type = type_string
        self.line = line
        self.description = ""
        self.items: list[Property[Any]] = []


def scan_bytes(data: bytes, path: str, encoding: str | None = None) -> PropertyBag | None:
    """The bag in ``data``, or None if only the full XML reader can tell."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return None
    head = _HEAD.match(text)
    if head is None:
        return None
    declared = head.group("encoding")
    if encoding is None and declared is not None and declared.lower() not in ("utf-8", "utf8"):
        return None
    try:
        return _scan(text, head.end(), path)
    except (_NotCanonicalError, ConfigError):
        return None


def _covers(tokens: list[Any], length: int) -> bool:
    return sum(map(len, map(itemgetter(0), tokens))) == length


def _scan(text: str, pos: int, path: str) -> PropertyBag:
    end = text.rfind(_END)
    if end < 0 or _TAIL.fullmatch(text, end + len(_END)) is None:
        raise _NotCanonicalError  # only comments may follow </properties>
    # ``]]>`` may not appear in text (``]]&gt;`` may), and is rare enough in comments and
    # attributes that one search of the raw file beats one per text; the search for ``]`` first
    # is there because only one-character searches are memchr() fast.
    if text.find("]", pos, end) >= 0 and text.find("]]>", pos, end) >= 0:
        raise _NotCanonicalError
    line = 1 + text.count("\n", 0, pos)
    tokens = _LINE.findall(text, pos, end)
    starts: Iterable[int]
    # Each token holds at least one line break: if the span holds no more, each holds one.
    if _covers(tokens, end - pos) and text.count("\n", pos, end) == len(tokens):
        starts = range(line, line + len(tokens))
    else:
        tokens = _TOKEN.findall(text, pos, end)
        if not _covers(tokens, end - pos):
            raise _NotCanonicalError  # something between the tokens is not one of them
        # the line each token starts on, counted without a Python-level step per token
        starts = accumulate(map(methodcaller("count", "\n"), map(itemgetter(0), tokens)), initial=line)
    # Files with no ``&`` at all, nearly all of them, pay one search for their references.
    referenced = "&" in text
    if referenced:
        tokens = list(map(_decoded, tokens))
    levels = [_Level("", "PropertyBag", line)]
    top = levels[0]
    items = top.items
    add = items.append
    new = object.__new__
    double = SIMPLE_TYPES["double"]
    to_double = double.convert
    ascii_file = not referenced and text.isascii()  # a reference may stand for any character
    for token, here in zip(tokens, starts, strict=False):  # starts has one more: the end
        _, name, type_string, description, value, struct_name, struct_type, opening, inner, close = token
        if type_string:
            if type_string == "double" and "_" not in value and (ascii_file or value.isascii()):
                # Most large files are mostly doubles: they are read here, built as
                # Property.trusted builds them (inlined: this loop is the reader's hot path);
                # every other type, and every text float() refuses, takes the general path.
                try:
                    number = float(value)
                except ValueError:
                    pass
                else:
                    prop = new(Property)
                    prop._name = name
                    prop._type_info = double
                    prop._convert = to_double
                    prop._value = number
                    prop.description = description
                    prop._source = (path, here)
                    add(prop)
                    continue
            add(simple_property(path, name, type_string, value, description, here))
        elif struct_type:
            top = _Level(struct_name, struct_type, here)
            levels.append(top)
            add = top.items.append
        elif close:
            if len(levels) == 1:
                raise _NotCanonicalError
            done = levels.pop()
            top = levels[-1]
            add = top.items.append
            bag = PropertyBag(done.type)
            bag.extend(done.items)
            add(Property.trusted(done.name, bag, BAG_TYPE, done.description, SourceLocation(path, done.line)))
        elif opening:
            top.description = inner
        # else a comment
    if len(levels) != 1:
        raise _NotCanonicalError
    root = PropertyBag()
    root.extend(items)
    return root
