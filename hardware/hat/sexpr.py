"""KiCad S-expressions: bare atoms, quoted strings and numbers, written and read."""

from __future__ import annotations

import re


class Sym(str):
    """A bare (unquoted) atom such as `yes`, `smd` or a keyword."""

    __slots__ = ()


SExpr = str | int | float | Sym | list["SExpr"]


def num(value: float) -> str:
    """A number as KiCad writes it: at most 4 decimals, no trailing zeros, no '-0'."""
    text = f"{value:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def quote(text: str) -> str:
    """A double-quoted string with KiCad's escapes."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def dumps(node: SExpr, indent: int = 0) -> str:
    """Text of one node; lists that hold lists are broken over lines with tabs."""
    if isinstance(node, Sym):
        return str(node)
    if isinstance(node, str):
        return quote(node)
    if isinstance(node, bool):
        raise TypeError("booleans are written as Sym('yes') / Sym('no')")
    if isinstance(node, int):
        return str(node)
    if isinstance(node, float):
        return num(node)
    if not any(isinstance(item, list) for item in node):
        return "(" + " ".join(dumps(item) for item in node) + ")"
    pad = "\t" * (indent + 1)
    parts = []
    for item in node:
        if isinstance(item, list):
            parts.append("\n" + pad + dumps(item, indent + 1))
        else:
            parts.append(" " + dumps(item))
    return "(" + "".join(parts).lstrip(" ") + "\n" + "\t" * indent + ")"


_TOKEN = re.compile(r'\s*(?:(\()|(\))|"((?:[^"\\]|\\.)*)"|([^\s()"]+))', re.S)


def loads(text: str) -> SExpr:
    """Parse one S-expression: quoted strings become str, bare atoms Sym (numbers stay Sym)."""
    stack: list[list[SExpr]] = [[]]
    pos = 0
    end = len(text.rstrip())
    while pos < end:
        match = _TOKEN.match(text, pos)
        if match is None:
            raise ValueError(f"s-expression: cannot read at offset {pos}")
        pos = match.end()
        opening, closing, quoted, atom = match.groups()
        if opening:
            stack.append([])
        elif closing:
            if len(stack) < 2:
                raise ValueError(f"s-expression: unbalanced ')' at offset {pos}")
            done = stack.pop()
            stack[-1].append(done)
        elif quoted is not None:
            stack[-1].append(re.sub(r"\\(.)", lambda m: "\n" if m[1] == "n" else m[1], quoted))
        else:
            stack[-1].append(Sym(atom))
    if len(stack) != 1 or len(stack[0]) != 1:
        raise ValueError("s-expression: unbalanced parentheses or several top-level nodes")
    return stack[0][0]


def children(node: SExpr, head: str) -> list[list[SExpr]]:
    """The sub-lists of `node` whose first atom is `head`."""
    if not isinstance(node, list):
        return []
    return [c for c in node if isinstance(c, list) and c and c[0] == head]


def child(node: SExpr, head: str) -> list[SExpr]:
    """The one sub-list of `node` headed `head` (ValueError when missing)."""
    found = children(node, head)
    if not found:
        raise ValueError(f"s-expression: no ({head} ...) in node")
    return found[0]


def number(node: SExpr) -> float:
    """A numeric atom as a float (ValueError for lists)."""
    if isinstance(node, list):
        raise ValueError("s-expression: expected a number, got a list")
    return float(node)
