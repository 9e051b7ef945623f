# SPDX-License-Identifier: GPL-3.0-or-later
"""Text of the database files the exporter writes: numbers as the shortest
decimal that reads back as the same 32-bit float, attributes, the XML head,
and ``Src`` (file content to copy from a path instead of bytes)."""

from xml.sax.saxutils import quoteattr

import numpy as np


def num(x):
    """Shortest decimal that reads back as the same 32-bit float (the format stores float32)."""
    f = np.float32(x)
    if f == 0 or not np.isfinite(f):
        return "0"
    return np.format_float_positional(f, unique=True, trim='-')


def nums(v):
    return " ".join(num(x) for x in v)


def attrs(pairs):
    return "".join(" %s=%s" % (k, quoteattr(str(v))) for k, v in pairs if v is not None)


XML_HEAD = '<?xml version="1.0" encoding="UTF-8"?>\n'


class Src:
    """File content to copy from a path (instead of bytes in memory)."""
    __slots__ = ("path",)

    def __init__(self, path):
        self.path = path
