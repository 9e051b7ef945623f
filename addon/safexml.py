# SPDX-License-Identifier: GPL-3.0-or-later
"""XML read safely: UTF-8 only, any DOCTYPE (hence any entity) refused,
nothing fetched, at most 64 MiB."""

import re
import xml.etree.ElementTree as ET


class XMLRefused(ValueError):
    pass


_DOCTYPE = re.compile(rb"<!DOCTYPE", re.IGNORECASE)


def parse_xml_bytes(data, what="file"):
    """An Element from UTF-8 XML bytes; a DOCTYPE (hence any entity) is refused."""
    if data[:2] in (b"\xff\xfe", b"\xfe\xff") or data[:4] in (b"\x00\x00\xfe\xff",):
        raise XMLRefused("%s: not UTF-8" % what)
    if _DOCTYPE.search(data):
        raise XMLRefused("%s: a DOCTYPE is not allowed" % what)
    try:
        return ET.fromstring(data)
    except ET.ParseError as exc:
        raise XMLRefused("%s: malformed XML: %s" % (what, exc)) from None


def parse_xml_file(path):
    with open(path, "rb") as f:
        data = f.read(64 * 1024 * 1024 + 1)
    if len(data) > 64 * 1024 * 1024:
        raise XMLRefused("%s: larger than 64 MiB" % path)
    return parse_xml_bytes(data, path)


def tokens(text):
    return sorted(set((text or "").split()))
