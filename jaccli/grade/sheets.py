"""Problem sheets: each question with one student's values (``jaccli grade --sheet``).

In: an :class:`Assignment` loaded for one student (``load_assignment(..., student=ID)``).
Out: the sheet as data (:func:`sheet`: ``questions[].parameters`` and ``questions[].q``,
in the file's units), as text (:func:`sheet_text`) or as a LaTeX document
(:func:`sheet_latex`). ``{NAME}`` in a question's ``text`` is replaced by the value of
parameter NAME, ``{q}`` by the configuration.
"""

from __future__ import annotations

import re

from .files import Assignment


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def sheet(assignment: Assignment) -> dict:
    """The student's problem sheet as data: student, assignment, and per question id,
    text (values filled in), robot, quantity, unit, parameters, q."""
    questions = []
    for q in assignment.questions:
        params, qs = q.values.get("parameters") or {}, q.values.get("q")
        text = q.text or ""
        for k, v in params.items():
            text = text.replace("{" + k + "}", _fmt(v))
        if qs is not None:
            text = text.replace("{q}", "(" + ", ".join(map(_fmt, qs)) + ")")
        questions.append({"id": q.id, "text": text, "robot": q.robot, "quantity": q.quantity, "unit": q.unit,
                          "parameters": params, "q": qs})
    return {"student": assignment.student, "assignment": assignment.path, "questions": questions}


def _values_line(item: dict) -> str:
    parts = [f"robot {item['robot']}", f"quantity {item['quantity']}"]
    if item["parameters"]:
        parts.append(", ".join(f"{k} = {_fmt(v)}" for k, v in item["parameters"].items()))
    if item["q"] is not None:
        parts.append("q = (" + ", ".join(map(_fmt, item["q"])) + ")" + (" in degrees" if item["unit"] == "deg" else ""))
    return "; ".join(parts)


def sheet_text(data: dict) -> str:
    """The sheet as plain text: a title, then each question's text and values."""
    lines = [f"Problem sheet for {data['student']} ({data['assignment']})", ""]
    for k, item in enumerate(data["questions"], 1):
        lines.append(f"{k}. {item['id']}: {item['text']}".rstrip(": ").rstrip())
        lines.append(f"   {_values_line(item)}")
    return "\n".join(lines) + "\n"


_LATEX = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
          "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}"}


def latex_escape(text: str) -> str:
    return re.sub(r"[\\&%$#_{}~^]", lambda m: _LATEX[m.group()], str(text))


def sheet_latex(data: dict) -> str:
    """The sheet as a LaTeX document to hand out."""
    items = "\n".join(f"  \\item \\textbf{{{latex_escape(item['id'])}}}. {latex_escape(item['text'])}\\\\\n"
                      f"    {latex_escape(_values_line(item))}" for item in data["questions"])
    return ("\\documentclass{article}\n\\begin{document}\n"
            f"\\section*{{Problem sheet: {latex_escape(data['student'])}}}\n"
            f"\\begin{{enumerate}}\n{items}\n\\end{{enumerate}}\n\\end{{document}}\n")
