"""Griffe extension for the API pages: the docstrings are written for Sphinx (``:func:`run```,
````code````, ``::`` before a literal block); mkdocstrings renders Markdown, so the roles become
code spans, double backquotes single ones and ``::`` a colon before an indented (code) block."""

from __future__ import annotations

import re

import griffe

_ROLE = re.compile(r":(?:py:)?\w+:`~?([^`]+)`")


def markdown(text: str) -> str:
    text = _ROLE.sub(r"`\1`", text)
    text = text.replace("``", "`")
    text = re.sub(r"(?m)^[ \t]*::[ \t]*\n", "", text)  # a "::" line of its own introduces the block
    return re.sub(r"(\S)::\n", r"\1:\n", text)


class SphinxRoles(griffe.Extension):
    def on_object(self, *, obj, **kwargs) -> None:  # griffe calls one of the two, by version; the rewrite is idempotent
        if obj.docstring is not None:
            obj.docstring.value = markdown(obj.docstring.value)

    def on_instance(self, *, obj, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = markdown(obj.docstring.value)
