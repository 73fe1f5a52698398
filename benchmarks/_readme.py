"""Rewriting the README's generated parts: the text between a pair of HTML-comment markers."""

from __future__ import annotations


def replace_between(text: str, start: str, end: str, body: str) -> str:
    """``text`` with what stands between the markers ``start`` and ``end`` replaced by ``body``
    (unchanged when a marker is missing)."""
    if start not in text or end not in text:
        return text
    head, rest = text.split(start, 1)
    _, tail = rest.split(end, 1)
    return f"{head}{start}\n{body}\n{end}{tail}"
