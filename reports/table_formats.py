"""Tables (:mod:`.tables`) as Markdown, LaTeX (booktabs), CSV or HTML text (pure string functions).

Every piece of text that comes from a run (method, task and agent names) goes through the format's escape
function: :func:`escape_latex` (the ten LaTeX specials, plus ``< > |`` and the symbols ``± ↑ ↓``),
:func:`escape_markdown` (pipes, backslashes, emphasis / code / link characters, ``<``, newlines) and
:func:`escape_html` (``& < > " '``). CSV is quoted by :mod:`csv` and holds the raw numbers: one line per table
cell (``table, row, column, text, mean, ci_low, ci_high, n, delta``, with the row's task / budget / method /
optimizer / when), so it can be re-analysed without parsing ``±`` strings.

LaTeX: :func:`render_latex` gives a complete ``article`` document (``booktabs``; compiles with ``pdflatex``);
``standalone=False`` gives only the ``table`` environments for ``\\input``.
"""

from __future__ import annotations

import csv
import html
import io
from collections.abc import Sequence

from .tables import DOWN, UP, Column, Num, Table, Text

FORMATS = ("md", "latex", "csv", "html")

_LATEX_SPECIALS = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    "<": r"\textless{}",
    ">": r"\textgreater{}",
    "|": r"\textbar{}",
    "±": r"$\pm$",
    "↑": r"$\uparrow$",
    "↓": r"$\downarrow$",
    "→": r"$\rightarrow$",
}
_MD_SPECIALS = set("\\|*_`[]<>#")


def escape_latex(text: str) -> str:
    """``text`` safe in LaTeX text mode."""
    return "".join(_LATEX_SPECIALS.get(ch, ch) for ch in str(text).replace("\n", " "))


def escape_markdown(text: str) -> str:
    """``text`` safe in a Markdown (GitHub) table cell: specials backslash-escaped, newlines as spaces."""
    return "".join("\\" + ch if ch in _MD_SPECIALS else ch for ch in str(text).replace("\r", "").replace("\n", " "))


def escape_html(text: str) -> str:
    return html.escape(str(text), quote=True)


# ------------------------------------------------------------------------------------------ numbers
def _fmt(x: float, digits: int) -> str:
    s = f"{x:.{digits}f}"
    return "0." + "0" * digits if s.startswith("-") and float(s) == 0 else s  # no "-0.00"


def num_parts(cell: Num) -> tuple[str, str | None, tuple[str, str] | None]:
    """(mean, half CI or None, (arrow up/down/'', |delta|) or None) as strings; mean "-" when undefined."""
    st = cell.stat
    if st.mean is None:
        return "-", None, None
    mean = _fmt(st.mean, cell.digits)
    half = None
    if st.n > 1 and st.half_width is not None:
        half = _fmt(st.half_width, cell.digits)
    delta = None
    if cell.delta is not None:
        d = _fmt(abs(cell.delta), cell.digits)
        arrow = "" if float(d) == 0 else (UP if cell.delta > 0 else DOWN)
        delta = (arrow, d)
    return mean, half, delta


def _arrow(kind: str, fmt: str) -> str:
    if not kind:
        return {"latex": "$\\pm$", "html": "&plusmn;"}.get(fmt, "±")
    table = {
        "latex": {UP: r"$\uparrow$", DOWN: r"$\downarrow$"},
        "html": {UP: "&uarr;", DOWN: "&darr;"},
    }
    return table.get(fmt, {UP: "↑", DOWN: "↓"})[kind]


def format_num(cell: Num, fmt: str) -> str:
    """A number cell as text of format ``fmt`` (md, latex, html, text)."""
    mean, half, delta = num_parts(cell)
    if mean == "-":
        return "-"
    pm = {"latex": r"\pm", "html": "&plusmn;"}.get(fmt, "±")
    if fmt == "latex":
        core = mean if half is None else f"{mean} {pm} {half}"
        core = f"\\mathbf{{{core}}}" if cell.bold else core
        out = f"${core}$"
    else:
        core = mean if half is None else f"{mean} {pm} {half}"
        if cell.bold:
            core = f"<b>{core}</b>" if fmt == "html" else f"**{core}**" if fmt == "md" else core
        out = core
    if delta is not None:
        out += f" ({_arrow(delta[0], fmt)} {delta[1]})" if delta[0] else f" ({delta[1]})"
    return out


def format_cell(cell, fmt: str) -> str:
    if isinstance(cell, Num):
        return format_num(cell, fmt)
    text = cell.text if isinstance(cell, Text) else ""
    return {"latex": escape_latex, "md": escape_markdown, "html": escape_html}.get(fmt, str)(text)


def column_title(col: Column, fmt: str) -> str:
    """A column header in ``fmt``; math titles ``A_T`` become ``$A_T$`` / ``A<sub>T</sub>`` / ``A_T``."""
    arrow = {UP: "↑", DOWN: "↓"}.get(col.arrow or "", "")
    if fmt == "latex":
        if col.math:
            base, _, sub = col.title.partition("_")
            title = f"{base}_{{{sub}}}" if sub else base
            marks = {UP: r" \uparrow", DOWN: r" \downarrow"}.get(col.arrow or "", "")
            return f"${title}{marks}$"
        return escape_latex(col.title) + (f" {_arrow(col.arrow, 'latex')}" if arrow else "")
    if fmt == "html":
        if col.math:
            base, _, sub = col.title.partition("_")
            title = escape_html(base) + (f"<sub>{escape_html(sub)}</sub>" if sub else "")
        else:
            title = escape_html(col.title)
        return title + (f" {_arrow(col.arrow, 'html')}" if arrow else "")
    title = col.title
    if fmt == "md":
        title = escape_markdown(title)
        title = title.replace("\\_", "_") if col.math else title  # A_T reads fine unescaped inside a header
    return f"{title} {arrow}".strip()


# ------------------------------------------------------------------------------------------ Markdown
def render_markdown_table(table: Table) -> str:
    from tabulate import tabulate

    headers = []
    for c in table.columns:
        t = column_title(c, "md")
        headers.append(f"{escape_markdown(c.group)} {t}" if c.group else t)
    body = [[format_cell(r.cells.get(c.key), "md") for c in table.columns] for r in table.rows]
    align = ["right" if c.numeric else "left" for c in table.columns]
    text = tabulate(body, headers=headers, tablefmt="github", disable_numparse=True, colalign=align)
    out = [f"### {escape_markdown(table.title)}", "", text, "", escape_markdown(table.caption)]
    out += [f"\n{escape_markdown(n)}" for n in table.notes]
    return "\n".join(out) + "\n"


def render_markdown(tables: Sequence[Table], title: str | None = None) -> str:
    parts = [f"# {escape_markdown(title)}\n"] if title else []
    parts += [render_markdown_table(t) for t in tables]
    return "\n".join(parts)


# ------------------------------------------------------------------------------------------ LaTeX
def _latex_groups(cols: Sequence[Column]) -> list[tuple[str | None, int, int]]:
    """Runs of equal ``group`` over the columns: [(group, first index, last index)]."""
    runs: list[tuple[str | None, int, int]] = []
    for i, c in enumerate(cols):
        if runs and runs[-1][0] == c.group:
            runs[-1] = (c.group, runs[-1][1], i)
        else:
            runs.append((c.group, i, i))
    return runs


def render_latex_table(table: Table) -> str:
    cols = table.columns
    spec = "".join(f"p{{{c.wrap}}}" if c.wrap else "r" if c.numeric else "l" for c in cols)
    lines = [
        r"\begin{table}[htbp]",
        r"\centering",
        r"\small",
        f"\\caption{{{escape_latex(table.caption)}}}",
        f"\\label{{tab:{table.name}}}",
        f"\\begin{{tabular}}{{{spec}}}",
        r"\toprule",
    ]
    runs = _latex_groups(cols)
    if any(g for g, _, _ in runs):
        heads, rules = [], []
        for g, a, b in runs:
            span = b - a + 1
            if g:
                heads.append(f"\\multicolumn{{{span}}}{{c}}{{{escape_latex(g)}}}")
                rules.append(f"\\cmidrule(lr){{{a + 1}-{b + 1}}}")
            else:
                heads.extend([""] * span)
        lines.append(" & ".join(heads) + r" \\")
        lines.append("".join(rules))
    lines.append(" & ".join(column_title(c, "latex") for c in cols) + r" \\")
    lines.append(r"\midrule")
    for r in table.rows:
        if r.rule_above:
            lines.append(r"\midrule")
        lines.append(" & ".join(format_cell(r.cells.get(c.key), "latex") for c in cols) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    for n in table.notes:
        lines.append(f"\\par\\smallskip\\footnotesize {escape_latex(n)}")
    lines.append(r"\end{table}")
    return "\n".join(lines) + "\n"


def render_latex(tables: Sequence[Table], standalone: bool = True, title: str | None = None) -> str:
    body = "\n".join(render_latex_table(t) for t in tables)
    if not standalone:
        return body
    head = [
        r"\documentclass[10pt]{article}",
        r"\usepackage[utf8]{inputenc}",
        r"\usepackage[margin=1.5cm,landscape]{geometry}",
        r"\usepackage{booktabs}",
        r"\begin{document}",
    ]
    if title:
        head.append(f"\\section*{{{escape_latex(title)}}}")
    return "\n".join(head) + "\n" + body + "\\end{document}\n"


# ------------------------------------------------------------------------------------------ CSV
CSV_FIELDS = ("table", "task", "budget", "method", "optimizer", "when", "row", "column", "text", "mean", "ci_low",
              "ci_high", "n", "delta")  # fmt: skip


def render_csv(tables: Sequence[Table]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_FIELDS, lineterminator="\n")
    w.writeheader()
    for t in tables:
        label_key = "method"
        for r in t.rows:
            row_label = r.cells[label_key].text if isinstance(r.cells.get(label_key), Text) else ""
            for c in t.columns:
                cell = r.cells.get(c.key)
                rec = {"table": t.name, "row": row_label, "column": c.key, **{k: r.meta.get(k, "") for k in
                       ("task", "budget", "method", "optimizer", "when")}}  # fmt: skip
                if isinstance(cell, Num):
                    st = cell.stat
                    rec.update(
                        mean=_csv_num(st.mean), ci_low=_csv_num(st.low), ci_high=_csv_num(st.high), n=st.n,
                        delta=_csv_num(cell.delta), text=format_num(cell, "text"),
                    )  # fmt: skip
                elif isinstance(cell, Text):
                    rec["text"] = cell.text
                w.writerow(rec)
    return buf.getvalue()


def _csv_num(x) -> str:
    return "" if x is None else repr(float(x))


# ------------------------------------------------------------------------------------------ HTML
_CSS = (
    "body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin:1em 0}"
    "th,td{padding:.25em .7em}thead tr:first-child th{border-top:2px solid #000}"
    "thead tr:last-child th{border-bottom:1px solid #000}tbody tr:last-child td{border-bottom:2px solid #000}"
    "tr.rule td{border-top:1px solid #000}td.num{text-align:right}caption{caption-side:bottom;max-width:60em;"
    "text-align:left;font-size:.9em;padding-top:.5em}"
)


def render_html_table(table: Table) -> str:
    cols = table.columns
    out = [f"<h2>{escape_html(table.title)}</h2>", f'<table id="{escape_html(table.name)}">']
    out.append(f"<caption>{escape_html(table.caption)}</caption>")
    out.append("<thead>")
    runs = _latex_groups(cols)
    if any(g for g, _, _ in runs):
        cells = []
        for g, a, b in runs:
            span = b - a + 1
            if g:
                cells.append(f'<th colspan="{span}">{escape_html(g)}</th>')
            else:
                cells.extend(["<th></th>"] * span)
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("<tr>" + "".join(f"<th>{column_title(c, 'html')}</th>" for c in cols) + "</tr>")
    out.append("</thead>")
    out.append("<tbody>")
    for r in table.rows:
        cls = ' class="rule"' if r.rule_above else ""
        tds = []
        for c in cols:
            klass = ' class="num"' if c.numeric else ""
            tds.append(f"<td{klass}>{format_cell(r.cells.get(c.key), 'html')}</td>")
        out.append(f"<tr{cls}>" + "".join(tds) + "</tr>")
    out.append("</tbody>")
    out.append("</table>")
    out += [f"<p>{escape_html(n)}</p>" for n in table.notes]
    return "\n".join(out) + "\n"


def render_html(tables: Sequence[Table], title: str | None = None) -> str:
    t = escape_html(title or "lh-bench report")
    head = f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n<title>{t}</title>\n'
    head += f"<style>{_CSS}</style>\n</head>\n<body>\n<h1>{t}</h1>\n"
    return head + "\n".join(render_html_table(tb) for tb in tables) + "</body>\n</html>\n"


def render(tables: Sequence[Table], fmt: str, title: str | None = None, standalone: bool = True) -> str:
    """All ``tables`` in format ``fmt`` (one of :data:`FORMATS`)."""
    if fmt == "md":
        return render_markdown(tables, title)
    if fmt == "latex":
        return render_latex(tables, standalone=standalone, title=title)
    if fmt == "csv":
        return render_csv(tables)
    if fmt == "html":
        return render_html(tables, title)
    raise ValueError(f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
