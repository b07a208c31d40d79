"""Read CPF (Orocos XML property) files into a PropertyBag.

As tolerant as the Orocos reader where it is tolerant: element order inside ``<simple>`` does
not matter, ``name`` may be absent (the entry is unnamed), duplicates are kept in file order, and
an unknown tag is skipped with a warning.  Unlike Orocos 1.6 an unknown ``type`` is an error (as
in 2.x), and so is a value that does not parse or does not fit its type: a file never loads
half-way.  Every property remembers the file and line it came from.

The DOCTYPE's ``cpf.dtd`` is never fetched, and no entities are expanded.
"""

from __future__ import annotations

import os
import re
from typing import TYPE_CHECKING, Any

from deployer.errors import ConfigError, SourceLocation
from deployer.interface.properties import BAG_TYPE, Property, PropertyBag
from deployer.marshalling.cpf_scanner import scan_bytes
from deployer.marshalling.reading import LOG, Problems, describe, gc_paused, simple_property

if TYPE_CHECKING:
    from lxml import etree

_POSITION_SUFFIX = re.compile(r", line \d+, column \d+$")  # lxml repeats the position in its message


def _parser(encoding: str | None) -> etree.XMLParser:
    from lxml import etree  # on the first file the scanner does not take: start-up need not pay

    return etree.XMLParser(
        encoding=encoding,
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        remove_comments=True,
        remove_pis=True,
        huge_tree=True,
    )


def parse_xml(data: bytes, path: str, encoding: str | None = None) -> etree._Element:
    """The root element, or a ConfigError at the line and column where the XML breaks.

    ``encoding`` overrides the document's declaration (for text that was already decoded).
    """
    from lxml import etree

    try:
        return etree.fromstring(data, _parser(encoding), base_url=path)
    except etree.XMLSyntaxError as exc:
        line, column = exc.position if exc.position else (None, None)
        message = _POSITION_SUFFIX.sub("", exc.msg)
        raise ConfigError(
            f"malformed XML: {message}",
            location=SourceLocation(path, line or 1, column or None),
            hint="fix the XML syntax; a CPF file is <properties> holding <simple> and <struct> elements",
        ) from None


def _line(element: etree._Element) -> int | None:
    line = element.sourceline
    return line if isinstance(line, int) else None


class _TreeReader:
    """Walks an lxml tree: handles every well-formed file, whatever its layout."""

    __slots__ = ("path", "problems")

    def __init__(self, path: str, problems: Problems) -> None:
        self.path = path
        self.problems = problems

    def warn(self, element: etree._Element, where: str) -> None:
        line = _line(element)
        if self.problems.collect:  # validating: a skipped tag is a problem worth fixing
            self.problems.report(
                ConfigError(
                    f"unrecognised XML tag <{element.tag}> in {where}; readers skip it",
                    location=SourceLocation(self.path, line),
                    hint="remove it, or fix its name (simple, struct, sequence, description, value)",
                )
            )
            return
        LOG.warning(
            "%s:%s: unrecognised XML tag <%s> in %s: ignoring it", self.path, line, element.tag, where
        )

    def fill(self, parent: etree._Element, bag: PropertyBag, where: str) -> str:
        """Add parent's children to ``bag``; returns the parent's own description."""
        description = ""
        found: list[Property[Any]] = []
        for child in parent:
            tag = child.tag
            if tag == "simple":
                try:
                    found.append(self.simple(child))
                except ConfigError as exc:
                    self.problems.report(exc)
            elif tag == "struct" or tag == "sequence":
                found.append(self.struct(child, tag))
            elif tag == "description":
                description = self.text(child)
            elif isinstance(tag, str):
                self.warn(child, where)
        bag.extend(found)
        return description

    def text(self, element: etree._Element) -> str:
        """The element's text; an entity the file never defines is an error, not a silent cut.

        With a DOCTYPE (every CPF file has one) and no DTD loaded, lxml keeps an unknown
        ``&name;`` as a node and ``.text`` stops before it: ``a&unknown;b`` would read as ``a``.
        """
        if len(element):
            from lxml import etree

            for child in element:
                if isinstance(child, etree._Entity):
                    raise ConfigError(
                        f"XML entity {child.text} in <{element.tag}> is not expanded; "
                        "a CPF file may use only the XML built-in entities",
                        location=SourceLocation(self.path, _line(element)),
                        hint="write &amp; for a literal '&'; CPF files know only &amp; &lt; &gt; "
                        "&quot; &apos; and &#NN; character references",
                    )
        return element.text or ""

    def simple(self, element: etree._Element) -> Property[Any]:
        name = element.get("name") or ""
        text: str | None = None
        description = ""
        for sub in element:
            tag = sub.tag
            if tag == "value":
                text = self.text(sub)
            elif tag == "description":
                description = self.text(sub)
            elif isinstance(tag, str):
                self.warn(sub, f"simple {name!r}")
        return simple_property(self.path, name, element.get("type"), text, description, _line(element))

    def struct(self, element: etree._Element, tag: str) -> Property[Any]:
        name = element.get("name") or ""
        location = SourceLocation(self.path, _line(element))
        if tag == "sequence":
            bag_type = "Sequence"
        else:
            given = element.get("type")
            bag_type = given or "PropertyBag"
            if given is None:
                self.problems.report(
                    ConfigError(
                        f"struct {describe(name)} has no type attribute",
                        location=location,
                        hint='give it a type, e.g. type="PropertyBag"',
                    )
                )
        sub = PropertyBag(bag_type)
        text = self.fill(element, sub, f"struct {name!r}")
        return Property.trusted(name, sub, BAG_TYPE, text, location)


def read_cpf_bytes(
    data: bytes, path: str = "<string>", problems: Problems | None = None, encoding: str | None = None
) -> PropertyBag:
    """Parse CPF text; ``problems`` (collecting) gathers every value error instead of raising.

    Files in the layout Orocos and we write go through a fast scanner; anything it does not
    recognise, including every error, is read again by lxml, which is the reference behaviour.
    (A file the scanner reads has no problem to collect, so collecting readers use it too.)
    """
    with gc_paused():
        fast = scan_bytes(data, path, encoding)
        if fast is not None:
            return fast
        return read_root(parse_xml(data, path, encoding), path, Problems() if problems is None else problems)


def read_root(root: etree._Element, path: str, problems: Problems) -> PropertyBag:
    """The bag of a parsed CPF document (see :func:`parse_xml`)."""
    reader = _TreeReader(path, problems)
    bag = PropertyBag()
    if root.tag != "properties":
        problems.report(
            ConfigError(
                f"expected a <properties> root element, found <{root.tag}>",
                location=SourceLocation(path, _line(root)),
                hint="a CPF file starts with <properties> after the XML declaration and DOCTYPE",
            )
        )
        return bag
    reader.fill(root, bag, "<properties>")
    return bag


def read_cpf_string(text: str, path: str = "<string>") -> PropertyBag:
    # Already decoded: whatever encoding the declaration names, these bytes are UTF-8.
    return read_cpf_bytes(text.encode("utf-8"), path, encoding="utf-8")


def read_cpf(path: str | os.PathLike[str]) -> PropertyBag:
    name = os.fspath(path)
    return read_cpf_bytes(read_bytes(name), name)


def read_bytes(path: str) -> bytes:
    try:
        with open(path, "rb") as stream:
            return stream.read()
    except OSError as exc:
        raise ConfigError(
            f"cannot read property file: {exc.strerror or exc}",
            location=SourceLocation(path),
            hint="check the file name and that the file is readable",
        ) from None
