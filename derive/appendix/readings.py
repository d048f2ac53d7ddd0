"""Literal and repaired readings of the printed equations.

The literal reading is the printed text as it stands. Where it cannot be read (an
unbalanced parenthesis) or reads as something the surrounding algebra shows was not
meant (a parenthesis closed too early), a *repaired* reading may be held -- but only as an
explicit list of edits against the printed text, each inserting or deleting one
parenthesis at a character offset. :func:`check_repair` proves mechanically that a
repaired text differs from the printed one by exactly those edits and that its token
stream, parentheses set aside, is the printed one. Whether the repaired reading is
*right* is then for the diff to say, against the derivation.

How the repairs were found: B.2 and B.4 by an exhaustive search over every move of one
parenthesis (each candidate parsed and evaluated against the derivation); B.1 and B.3 by
hand, reading the nesting depth of every parenthesis against the block structure
gamma^T M~ gamma (the same misplaced closing parenthesis as in B.2, plus one never or
too late closed). B.5 by hand, term by term: its top-level terms were matched one at a
time against the pieces of C11 = (d13 + gamma31 d33) gamma'31 + gamma41 d44 gamma'41
+ c11 + gamma31 (c13 + c31), and within the gamma41 d44 gamma'41 term the sub-terms'
coefficients were recovered by least squares (all +-1), which fixed where its brackets
belong; B.6-B.8 the same way (C12 = (d13 + gamma31 d33) gamma'32 + gamma41 d44
gamma'42 + c13 gamma32 + gamma41 c42; C21 = (d24 + gamma42 d44) gamma'41 + gamma32 d33
gamma'31 + gamma32 c31 + c24 gamma41; C22 = (d24 + gamma42 d44) gamma'42 + gamma32 d33
gamma'32 + c22 + gamma42 (c24 + c42)).
"""
from __future__ import annotations

from dataclasses import dataclass

from .latex import LatexError, strip_parentheses, tokenize
from .printed import PRINTED

__all__ = ["Edit", "REPAIRS", "repaired_text", "check_repair", "RepairError"]


@dataclass(frozen=True)
class Edit:
    """Insert or delete one parenthesis ``char`` at ``offset`` of the printed text.

    ``after`` is the printed text just before the offset (for the reader to find the
    place without counting characters); it is checked too.
    """

    op: str  # "insert" or "delete"
    offset: int
    char: str
    after: str
    why: str


class RepairError(AssertionError):
    """A listed repair does not do what it says."""


REPAIRS: dict[str, list[Edit]] = {
    "B.1": [
        Edit("delete", 490, ")", "((m_{13} a_{13}^2)/12 + m_{13} a_{13g}^2)",
             "this ')' closes (d13 - ((...)) d33) before its division by a13 sen(...) ..."),
        Edit("insert", 565, ")", "\\psi_{21} \\\\\n& - \\psi_{22}))",
             "... so close it after that division instead"),
        Edit("insert", 888, ")", "\\psi_{11} + \\psi_{12} - \\psi_{21} - \\psi_{22}))",
             "the '(' opened at '- ((a_{13} ...' is never closed: close it before '+ 2a_{12}'"),
    ],
    "B.2": [
        Edit("delete", 207, "(", "\\psi_{11} + \\psi_{12} - \\psi_{21} - \\psi_{22})) - ",
             "the group opened before 16 sen(psi22) ends before its division by 25 sen(...) ..."),
        Edit("insert", 292, "(", "a_{12} a_{13g} m_{13} \\cos(\\psi_{12}) - ",
             "... opened here instead, d33's product is divided by a13 sen(...) alone"),
    ],
    "B.3": [
        Edit("delete", 261, ")", "\\psi_{11} + \\psi_{12} - \\psi_{21})))",
             "this ')' closes (a23g^2 m23 - ...) before its division by a23 sen(...) ..."),
        Edit("insert", 377, ")", "a_{22} a_{23g} m_{23} \\cos(\\psi_{22}))",
             "... so the group runs on to cos(psi22), and the 20 sen(psi12) factor closes here"),
        Edit("insert", 606, ")", "\\psi_{11} + \\psi_{12} - \\psi_{21} - \\psi_{22}))",
             "the '(' of '- (a_{22} sen(psi22)(...)' is closed after its own division by a13 sen(...) ..."),
        Edit("delete", 810, ")", "((m_{13} a_{13}^2)/12 + m_{13} a_{13g}^2)",
             "... and not after d33, which closed the whole rest of the entry"),
    ],
    "B.4": [
        Edit("delete", 126, "(", "a_{22}^2 m_{23} + a_{23g}^2 m_{23} - ",
             "as in B.2: the group before 200a_{23} opens one parenthesis too early ..."),
        Edit("insert", 279, "(", "\\psi_{21}))(a_{23g}^2 m_{23} - ",
             "... and opens here instead, before the product with d44"),
    ],
    "B.5": [
        Edit('delete', 249, ')', '(\\psi_{11} - \\psi_{21} - \\psi_{22}))',
             "this ')' closes ((a13 sen + a12 sen)) before the rate bracket it multiplies ..."),
        Edit('delete', 586, ')', '\\psi_{12} - \\psi_{21} - \\psi_{22})))',
             '... and this one closes the first term before its division by a13 sen(...): the bracket runs on'),
        Edit('delete', 668, '(', 'psi_{21} - \\psi_{22})) \\\\\n& \\quad - ',
             "no group here: '- cos(psi11 + psi12)(...)/(a23 sen(...))' is the bracket's next term"),
        Edit('insert', 1156, ')', ' \\psi_{12} - \\psi_{21} - \\psi_{22}))',
             "the '(' before sen(psi11 + psi12) closes after its own division by a23 sen(...) ..."),
        Edit('insert', 1630, ')', 'psi_{12} - \\psi_{21} - \\psi_{22}))))',
             '... and the bracket and the gamma41 d44 factor close before the final / (a23 sen(...))'),
        Edit('delete', 2003, ')', '_{13}a_{13}^2)/12 + m_{13}a_{13g}^2)',
             "as in B.1: this ')' closes (d13 - ...) before its division by a13 sen(...)"),
        Edit('insert', 3575, ')', '\\psi_{12} - \\psi_{21} - \\psi_{22})))',
             'the rate bracket ((cos(psi21 + psi22) ...)) is never closed: close it ...'),
        Edit('insert', 3575, ')', '\\psi_{12} - \\psi_{21} - \\psi_{22})))',
             "... twice, before '+ (a_{12}a_{13g}'"),
        Edit('insert', 3773, ')', '(\\psi_{11} - \\psi_{21} - \\psi_{22}))',
             "close the product before its division '/ sen(...)'"),
        Edit('insert', 4027, ')', '(\\psi_{11} - \\psi_{21} - \\psi_{22}))',
             "close the product before its division '/ (a_{13} sen(...))'"),
    ],
    "B.6": [
        Edit('delete', 103, ')', '_{12} a_{13g} m_{13} \\cos(\\psi_{12})',
             'd13 + gamma31 d33 is one factor: its group does not close after d13 ...'),
        Edit('insert', 364, ')', ' \\psi_{12} - \\psi_{21} - \\psi_{22}))',
             '... but here, after the division by a13 sen(...), before the rate bracket'),
        Edit('delete', 868, '(', '_{12} - \\psi_{21} - \\psi_{22})) - ((',
             'a23 cos(psi21 + psi22)^2, the square of the cosine, not (a23 cos(...))^2 ...'),
        Edit('delete', 903, ')', '((a_{23} \\cos(\\psi_{21} + \\psi_{22})',
             '... (both parentheses go)'),
        Edit('delete', 1078, ')', '3} \\text{sen}(\\psi_{21} + \\psi_{22})',
             'a23 sen(psi21 + psi22)^2, the square of the sine: the group runs on to the rate'),
        Edit('delete', 1342, ')', ' + \\psi_{12} \\\\\n&\\quad - \\psi_{21}))',
             '(cos^2 + sin^2 terms)(a23 sen + a22 sen) is divided by a23 sen(...) as one product'),
        Edit('delete', 1444, ')', '2})) + (a_{22} \\text{sen}(\\psi_{22})',
             'a22 sen(psi22) multiplies the whole rate sum that follows ...'),
        Edit('insert', 1446, '(', ')) + (a_{22} \\text{sen}(\\psi_{22})) ',
             '... which opens here ...'),
        Edit('insert', 1636, '(', 'psi_{12} - \\psi_{21} - \\psi_{22}) + ',
             '... and whose second term (sin sin ...)/sen opens here'),
        Edit('delete', 1928, ')', '}))) + (a_{12} \\text{sen}(\\psi_{12})',
             "gamma41 d44 gamma'42: a12 sen(psi12) is not a group of its own"),
        Edit('delete', 2001, ')', '3g}^2) ((\\cos(\\psi_{11} + \\psi_{12})',
             "cos(psi11 + psi12)(...) is one term of gamma'42, divided by a23 sen(...) as a whole"),
        Edit('delete', 2822, ')', '+ (\\text{sen}(\\psi_{11} + \\psi_{12})',
             'sen(psi11 + psi12)(...) likewise'),
        Edit('delete', 3078, ')', '2})) + (a_{22} \\text{sen}(\\psi_{22})',
             'a22 sen(psi22) multiplies the cos^2/sin^2 sum that follows'),
        Edit('delete', 3116, ')', '((a_{13} \\cos(\\psi_{11} + \\psi_{12})',
             'a13 cos(psi11 + psi12)^2, the square of the cosine (as in B.5)'),
        Edit('delete', 3301, ')', '3} \\text{sen}(\\psi_{11} + \\psi_{12})',
             'a13 sen(psi11 + psi12)^2, the square of the sine'),
        Edit('insert', 3423, ')', '\\psi_{12} - \\psi_{21} - \\psi_{22})))',
             'close a22 sen(psi22)(...) before its division by a13 sen(...)'),
        Edit('insert', 3513, ')', '- \\psi_{21} \\\\\n&\\quad - \\psi_{22})))',
             "close the gamma41 d44 gamma'42 term before its final division by a23 sen(...)"),
    ],
    "B.7": [
        Edit('delete', 251, ')', '{11} + \\psi_{12} - \\\\\n& \\psi_{21})))',
             'the factor d24 + gamma42 d44 does not close before its division by a23 sen(...) ...'),
        Edit('insert', 361, ')', '_{22} a_{23g} m_{23} \\cos(\\psi_{22})',
             '... but after cos(psi22), before the rate bracket'),
        Edit('insert', 491, '(', '\\psi_{11} - \\psi_{21} - \\psi_{22})) ',
             'the sum of the cos^2 and sin^2 terms opens here ...'),
        Edit('delete', 526, ')', ' (a_{13} \\cos(\\psi_{11} + \\psi_{12})',
             'a13 cos(psi11 + psi12)^2, the square of the cosine (as in B.5)'),
        Edit('delete', 583, ')', '}{dt} \\\\\n& + \\frac{d\\psi_{12}}{dt}))',
             '... and the sum does not close after its first term'),
        Edit('delete', 702, ')', '3} \\text{sen}(\\psi_{11} + \\psi_{12})',
             'a13 sen(psi11 + psi12)^2, the square of the sine'),
        Edit('delete', 754, ')', '_{11}}{dt} + \\frac{d\\psi_{12}}{dt}))',
             "the second term's division by a23 sen(...) belongs inside the sum"),
        Edit('insert', 830, ')', '{12} - \\psi_{21} \\\\\n& - \\psi_{22})))',
             'close (a13 sen + a12 sen)(sum) before its division by a13 sen(...)'),
        Edit('delete', 966, ')', ' (a_{13} \\cos(\\psi_{11} + \\psi_{12})',
             "cos(psi11 + psi12)(a13 cos(...)(rate) + a12 rate cos(psi11)): this ')' closes too early"),
        Edit('delete', 1543, ')', '_{21}}{dt} + \\frac{d\\psi_{22}}{dt}))',
             'the sum ((cos cos ...)/sen + (sin sin ...)/sen) ends after its second division ...'),
        Edit('delete', 1729, ')', '_{21}}{dt} + \\frac{d\\psi_{22}}{dt}))',
             '... not before it'),
        Edit('delete', 2012, ')', ' (a_{13} \\cos(\\psi_{11} + \\psi_{12})',
             "cos(psi21 + psi22)(a13 cos(...)(rate) + a12 rate cos(psi11)): this ')' closes too early"),
        Edit('delete', 2426, ')', '_{11}}{dt} + \\frac{d\\psi_{12}}{dt}))',
             'the sum ((cos cos ...)/sen + (sin sin ...)/sen) ends after its second division ...'),
        Edit('delete', 2617, ')', '}{dt} + \\\\\n& \\frac{d\\psi_{12}}{dt}))',
             '... not before it'),
        Edit('delete', 3079, ')', '((a_{23} \\cos(\\psi_{21} + \\psi_{22})',
             'a23 cos(psi21 + psi22)^2, the square of the cosine'),
        Edit('delete', 3136, ')', '}{dt} \\\\\n& + \\frac{d\\psi_{22}}{dt}))',
             'the sum of the cos^2 and sin^2 terms does not close after its first term ...'),
        Edit('delete', 3306, ')', '}{dt} \\\\\n& + \\frac{d\\psi_{22}}{dt}))',
             "... nor before its second term's division"),
        Edit('insert', 3382, ')', '\\psi_{12} - \\psi_{21} - \\psi_{22})))',
             'close a12 sen(psi12)(...) before its division by a23 sen(...)'),
        Edit('insert', 3452, ')', '\\psi_{12} - \\psi_{21} - \\psi_{22})))',
             "close the gamma32 d33 gamma'31 term before its final division by a13 sen(...)"),
    ],
    "B.8": [
        Edit('delete', 174, ')', '+ \\psi_{12} - \\psi_{21} - \\psi_{22})',
             '(a23 sen(...) + a22 sen(...)) closes after a22 sen(...), not after a23 sen(...) ...'),
        Edit('insert', 365, ')', '_{22} a_{23g} m_{23} \\cos(\\psi_{22})',
             '... and the factor d24 + gamma42 d44 closes after cos(psi22)'),
        Edit('delete', 721, ')', '_{21}}{dt} + \\frac{d\\psi_{22}}{dt}))',
             'the sum ((cos cos ...)/sen + (sin sin ...)/sen) ends after its second division ...'),
        Edit('delete', 907, ')', '_{21}}{dt} + \\frac{d\\psi_{22}}{dt}))',
             "... so neither of these two ')' closes it early"),
        Edit('delete', 1496, ')', '((a_{13} \\cos(\\psi_{11} + \\psi_{12})',
             'a13 cos(psi11 + psi12)^2, the square of the cosine (as in B.5), not (a13 cos(...))^2'),
        Edit('delete', 1553, ')', '}{dt} \\\\\n& + \\frac{d\\psi_{12}}{dt}))',
             "the sum of the two cos^2/sin^2 terms ends after the second term's division ..."),
        Edit('delete', 1723, ')', '}{dt} \\\\\n& + \\frac{d\\psi_{12}}{dt}))',
             '... not before it'),
        Edit('insert', 1793, ')', ' \\psi_{12} - \\psi_{21} - \\psi_{22}))',
             '... here'),
        Edit('insert', 1868, ')', '_{12} - \\psi_{21} - \\\\\n& \\psi_{22}))',
             "close the rate bracket of gamma'42 after its division by a13 sen(...)"),
        Edit('delete', 2524, '(', '_{12} - \\psi_{21} - \\psi_{22})) - ((',
             'a23 cos(psi21 + psi22)^2, the square of the cosine, not (a23 cos(...))^2 ...'),
        Edit('delete', 2559, ')', '((a_{23} \\cos(\\psi_{21} + \\psi_{22})',
             '... (both parentheses go)'),
        Edit('delete', 2611, ')', '_{21}}{dt} + \\frac{d\\psi_{22}}{dt}))',
             'the ((...)/(a13 sen) + (...)/(a13 sen)) group closes after its second division ...'),
        Edit('delete', 2786, ')', '_{21}}{dt} + \\frac{d\\psi_{22}}{dt}))',
             '... not twice before it'),
        Edit('delete', 2984, ')', '(\\psi_{11} + \\psi_{12} - \\psi_{21}))',
             '(cos^2 + sin^2 terms)(a23 sen + a22 sen) is divided by a23 sen(...) as one product'),
        Edit('delete', 3198, ')', '_{11}}{dt} + \\frac{d\\psi_{12}}{dt}))',
             'the sum ((cos cos ...)/sen + (sin sin ...)/sen) ends after its second division ...'),
        Edit('delete', 3384, ')', '_{11}}{dt} + \\frac{d\\psi_{12}}{dt}))',
             '... not before it'),
        Edit('insert', 3522, ')', '\\psi_{12} - \\psi_{21} - \\psi_{22})))',
             "close the gamma32 d33 gamma'32 term before its final division by a13 sen(...)"),
    ],
}


def repaired_text(entry_id: str) -> str:
    """The printed text with the listed edits applied (from the last offset back)."""
    text = PRINTED[entry_id]
    for e in sorted(REPAIRS[entry_id], key=lambda e: -e.offset):
        if e.op == "delete":
            text = text[:e.offset] + text[e.offset + 1:]
        else:
            text = text[:e.offset] + e.char + text[e.offset:]
    return text


def check_repair(entry_id: str) -> str:
    """Prove that the repair of ``entry_id`` is only its listed parenthesis edits.

    Checks, for each edit, that it touches a parenthesis and stands where its ``after``
    text says; then that the token stream of the repaired text, parentheses set aside,
    equals the printed one. Returns the repaired text; raises RepairError otherwise.
    """
    printed = PRINTED[entry_id]
    for e in REPAIRS[entry_id]:
        if e.char not in "()":
            raise RepairError(f"{entry_id}: an edit may only touch a parenthesis, not {e.char!r}")
        if e.op == "delete" and printed[e.offset] != e.char:
            raise RepairError(f"{entry_id}: no {e.char!r} to delete at offset {e.offset} (found {printed[e.offset]!r})")
        if e.op not in ("insert", "delete"):
            raise RepairError(f"{entry_id}: unknown edit {e.op!r}")
        if not printed[: e.offset].endswith(e.after):
            raise RepairError(f"{entry_id}: the text before offset {e.offset} is not {e.after!r}")
    text = repaired_text(entry_id)
    if len(text) - len(printed) != sum(1 if e.op == "insert" else -1 for e in REPAIRS[entry_id]):
        raise RepairError(f"{entry_id}: the repaired text's length does not follow from the edits")
    try:
        same = strip_parentheses(tokenize(text)) == strip_parentheses(tokenize(printed))
    except LatexError as exc:
        raise RepairError(f"{entry_id}: {exc}") from None
    if not same:
        raise RepairError(f"{entry_id}: the repair changes more than parentheses")
    return text
