"""A reader for the thesis's OCR'd LaTeX: tokens with their offsets, then SymPy.

The grammar is the small one the appendices use: symbols a_{ij}, a_{ijg}, m_{ij},
psi_{ij}, rates \\frac{d\\psi_{ij}}{dt} (or \\dot{\\psi}_{ij}), accelerations
\\ddot{\\psi}_{ij}, numbers, + - / ^, \\frac{}{}, \\sqrt{}, \\text{sen} / \\sin / \\cos (with
^{-1} for the inverses), \\pm, parentheses, and implicit multiplication. Layout (line
breaks, alignment marks, \\left / \\right, equation labels, the left-hand side) is skipped.

Division and implicit multiplication bind equally, left to right: ``a/b c`` is
``(a/b) c``, the way the expressions were typed (they come from a CAS printing ``a/b*c``).
Every token keeps its offset in the printed text, so that repairs can be stated as edits
of that text and checked mechanically.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import sympy as sp

__all__ = ["Token", "tokenize", "parse", "LatexError", "strip_parentheses"]


class LatexError(ValueError):
    """The text cannot be read as an expression (e.g. unbalanced parentheses)."""


@dataclass(frozen=True)
class Token:
    kind: str  # SYM RATE ACC NUM FUNC FRAC SQRT OP LP RP LB RB EQ PM
    value: str
    pos: int


_SKIP = [
    r"\\begin\{aligned\}", r"\\end\{aligned\}", r"\\tag\{[^}]*\}", r"\(\\text\{[AB]\.\d+\}\)",
    r"\\quad\s*\(\d\.\d+\)", r"\\quad", r"\\\\", r"&", r"\\left\.", r"\\right\.", r"\\left", r"\\right",
    r"\\Big", r"\s+", r",", r";", r"\.(?=\s*\\quad)",
    # left-hand sides
    r"\\tilde\{[dc]\}_\{\d\d\}\(\\tilde\{\\mathbf\{q\}\}\)", r"[dck]_\{\d\d\}\(\\tilde\{\\mathbf\{q\}\}\)",
    r"\\frac\{d\}\{dt\}\s*\\left\(\\frac\{\\partial L\}\{\\partial \\dot\{q\}_\{i\d\}\}\s*\\right\)\s*-\s*"
    r"\\frac\{\\partial L\}\{\\partial q_\{i\d\}\}",
]
_RULES = [
    ("RATE", r"\\frac\{d\\psi_\{(\w+)\}\}\{dt\}"),
    ("RATE", r"\\dot\{\\psi\}_\{(\w+)\}"),
    ("ACC", r"\\ddot\{\\psi\}_\{(\w+)\}"),
    ("FUNC", r"(?:\\text\{(sen|sin|cos)\}|\\(sin|cos))(\^\{-1\})?"),
    ("FRAC", r"\\frac"),
    ("SQRT", r"\\sqrt"),
    ("PM", r"\\pm"),
    ("SYM", r"(a|m)_\{(\w+)\}"),
    ("SYM", r"\\(psi|tau)_\{(\w+)\}"),
    ("SYM", r"\\(varepsilon|zeta|kappa)"),
    ("SYM", r"\\(Upsilon|Gamma|Theta|theta)_(\w)"),
    ("SYM", r"(r)_(\d)"),
    ("SYM", r"\{\}\^0(x|y)_\{i3ORG\}"),
    ("NUM", r"\d+"),
    ("EQ", r"="),
    ("OP", r"[+\-/^]"),
    ("LP", r"\("), ("RP", r"\)"), ("LB", r"\{"), ("RB", r"\}"),
]
_MASTER = re.compile("|".join(f"(?P<S{k}>{p})" for k, p in enumerate(_SKIP)) + "|"
                     + "|".join(f"(?P<R{k}>{p})" for k, (_, p) in enumerate(_RULES)))


def _sym_name(kind: str, m: re.Match, text: str) -> str:
    s = m.group(0)
    if kind in ("RATE", "ACC"):
        return re.search(r"_\{(\w+)\}", s).group(1)
    if kind == "FUNC":
        name = "sin" if ("sen" in s or "sin" in s) else "cos"
        return ("a" + name) if "^{-1}" in s else name
    if kind == "SYM":
        if s.startswith("{}^0"):
            return "x_tool" if "x_" in s else "y_tool"
        if s.startswith("\\varepsilon"):
            return "varepsilon"
        if s.startswith("\\zeta") or s.startswith("\\kappa"):
            return s[1:]
        mm = re.match(r"\\?(\w+?)_\{?(\w+)\}?$", s)
        base, sub = mm.group(1), mm.group(2)
        if base in ("theta",):
            base = "Theta"  # eq 4.28 writes theta_i for Theta_i
        if base == "r":
            base = "Upsilon"  # eq 4.28's OCR reads Upsilon_i as r_i
        if base in ("psi", "tau"):
            return f"{base}{sub}"
        return f"{base}{sub}" if base in ("a", "m") else f"{base}_{sub}"
    return s


def tokenize(text: str) -> list[Token]:
    """Tokens of the printed text (layout skipped), each with its character offset."""
    tokens, pos = [], 0
    while pos < len(text):
        m = _MASTER.match(text, pos)
        if not m or m.end() == pos:
            raise LatexError(f"cannot read {text[pos:pos + 30]!r} at offset {pos}")
        name = m.lastgroup
        if name.startswith("R"):
            kind = _RULES[int(name[1:])][0]
            inner = re.match(_RULES[int(name[1:])][1], m.group(0))
            tokens.append(Token(kind, _sym_name(kind, inner, text), pos))
        pos = m.end()
    return tokens


def strip_parentheses(tokens: list[Token]) -> list[tuple[str, str]]:
    """The token stream without parentheses and offsets (what a repair must leave alone)."""
    return [(t.kind, t.value) for t in tokens if t.kind not in ("LP", "RP")]


class _Parser:
    def __init__(self, tokens: list[Token], symbols: dict):
        self.t = tokens
        self.i = 0
        self.symbols = symbols

    def peek(self, k=0):
        j = self.i + k
        return self.t[j] if j < len(self.t) else None

    def take(self, kind=None, value=None):
        tok = self.peek()
        if tok is None or (kind and tok.kind != kind) or (value and tok.value != value):
            where = f"offset {tok.pos}" if tok else "the end"
            raise LatexError(f"expected {value or kind} at {where}, got {tok.value if tok else 'nothing'}")
        self.i += 1
        return tok

    def expr(self):
        node = self.term()
        while (tok := self.peek()) is not None and ((tok.kind == "OP" and tok.value in "+-") or tok.kind == "PM"):
            self.i += 1
            rhs = self.term()
            if tok.kind == "PM":
                node = node + self.symbols["pm"] * rhs
            else:
                node = node + rhs if tok.value == "+" else node - rhs
        return node

    def _starts_atom(self, tok):
        return tok is not None and tok.kind in ("SYM", "RATE", "ACC", "NUM", "FUNC", "FRAC", "SQRT", "LP", "LB")

    def term(self):
        node = self.unary()
        while True:
            tok = self.peek()
            if tok is not None and tok.kind == "OP" and tok.value == "/":
                self.i += 1
                node = node / self.unary()
            elif self._starts_atom(tok):
                node = node * self.power()
            else:
                return node

    def unary(self):
        tok = self.peek()
        if tok is not None and tok.kind == "OP" and tok.value == "-":
            self.i += 1
            return -self.unary()
        if tok is not None and tok.kind == "OP" and tok.value == "+":
            self.i += 1
            return self.unary()
        return self.power()

    def power(self):
        base = self.atom()
        tok = self.peek()
        if tok is not None and tok.kind == "OP" and tok.value == "^":
            self.i += 1
            if self.peek() and self.peek().kind == "LB":
                self.take("LB")
                exp = self.expr()
                self.take("RB")
            else:
                exp = sp.Integer(int(self.take("NUM").value))
            return base ** exp
        return base

    def group(self):
        tok = self.peek()
        if tok is not None and tok.kind == "LB":
            self.take("LB")
            node = self.expr()
            self.take("RB")
            return node
        self.take("LP")
        node = self.expr()
        self.take("RP")
        return node

    def atom(self):
        tok = self.peek()
        if tok is None:
            raise LatexError("expression ends early")
        if tok.kind == "NUM":
            self.i += 1
            return sp.Integer(int(tok.value))
        if tok.kind == "SYM":
            self.i += 1
            return self.symbols.setdefault(tok.value, sp.Symbol(tok.value, real=True))
        if tok.kind == "RATE":
            self.i += 1
            return self.symbols.setdefault("d" + ("psi" + tok.value), sp.Symbol("dpsi" + tok.value, real=True))
        if tok.kind == "ACC":
            self.i += 1
            return self.symbols.setdefault("ddpsi" + tok.value, sp.Symbol("ddpsi" + tok.value, real=True))
        if tok.kind in ("LP", "LB"):
            return self.group()
        if tok.kind == "FRAC":
            self.i += 1
            num = self.group()
            den = self.group()
            return num / den
        if tok.kind == "SQRT":
            self.i += 1
            return sp.sqrt(self.group())
        if tok.kind == "FUNC":
            self.i += 1
            arg = self.group()
            # sen(x)^2 is (sen x)^2: the power binds to the call (see power()).
            return {"sin": sp.sin, "cos": sp.cos, "asin": sp.asin, "acos": sp.acos}[tok.value](arg, evaluate=False)
        raise LatexError(f"unexpected {tok.value!r} at offset {tok.pos}")


def parse(text: str, side: str = "rhs", symbols: dict | None = None) -> sp.Expr:
    """Read one printed equation. ``side``: "rhs" (after the first =) or "middle"
    (between the first and the second =, for eqs 5.40/5.41 which end in = tau).

    Raises LatexError for unbalanced parentheses or anything else unreadable.
    """
    tokens = tokenize(text)
    depth = 0
    for tok in tokens:
        depth += {"LP": 1, "RP": -1}.get(tok.kind, 0)
        if depth < 0:
            raise LatexError(f"unbalanced parentheses: a ')' at offset {tok.pos} closes nothing")
    if depth:
        raise LatexError(f"unbalanced parentheses: {depth} '(' never closed")
    eqs = [k for k, t in enumerate(tokens) if t.kind == "EQ"]
    if side == "rhs":
        body = tokens[eqs[0] + 1:] if eqs else tokens
    else:
        body = tokens[eqs[0] + 1:eqs[1]]
    symbols = {} if symbols is None else symbols
    symbols.setdefault("pm", sp.Symbol("pm", real=True))
    p = _Parser(body, symbols)
    node = p.expr()
    if p.peek() is not None:
        raise LatexError(f"unexpected {p.peek().value!r} at offset {p.peek().pos}")
    return node
