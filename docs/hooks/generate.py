"""MkDocs hook: the pages that are generated from the code and the committed results, so that
they cannot drift from them.

* ``reference/case-file.md``: one table per section of the case file, walked from the pydantic
  schema (:class:`sloshsph.config.Case`; each field's description holds its unit and meaning);
* ``reference/cli.md``: every command of the typer app (:mod:`sloshsph.cli`) with its
  arguments and options, read through click's introspection;
* ``validation/*.md``: the validation gallery, one page per case, from the committed
  ``validation/results/*.json`` (the data ``validation/RESULTS.md`` is written from) with the
  case's figure from ``validation/figures/``.

The pages exist only in the build (``File.generated``); nothing is written into ``docs/``.
"""

from __future__ import annotations

import inspect
import json
import re
import types
import typing
from pathlib import Path

from mkdocs.structure.files import File, Files
from pydantic import BaseModel
from pydantic_core import PydanticUndefined

ROOT = Path(__file__).resolve().parents[2]
VALIDATION = ROOT / "validation"
# where docs/validation/index.md takes the generated table of the cases
SUMMARY = "<!-- validation summary -->"
# where docs/reference/cases.md takes the generated list of the built-in cases
CASES = "<!-- built-in cases -->"


# --------------------------------------------------------------------------------------------
# the case file
# --------------------------------------------------------------------------------------------
def _models_in(annotation) -> list[type[BaseModel]]:
    """The pydantic models an annotation holds (``X``, ``list[X]``, ``X | None``)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    found = []
    for arg in typing.get_args(annotation):
        found += _models_in(arg)
    return found


def _is_list(annotation) -> bool:
    if typing.get_origin(annotation) is list:
        return True
    return any(_is_list(a) for a in typing.get_args(annotation) if typing.get_origin(a) is not typing.Annotated)


_BOUNDS = (("gt", ">"), ("ge", "≥"), ("lt", "<"), ("le", "≤"))


def _bounds(meta) -> str:
    """The bounds a number must keep (``Field(gt=0, le=0.5)``): ``> 0, ≤ 0.5``."""
    found = []
    for m in meta:
        for bound in [m, *getattr(m, "metadata", [])]:
            for attr, sign in _BOUNDS:
                value = getattr(bound, attr, None)
                if value is not None and not isinstance(value, bool):
                    found.append(f"{sign} {value}")
    return ", ".join(dict.fromkeys(found))


def _type_name(annotation) -> str:
    """A short, readable type: ``float``, ``"auto" | float``, ``[float, float]``, ``"a" | "b"``."""
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        base, *meta = args
        bounds = _bounds(meta)
        if bounds and typing.get_origin(base) is not list:
            return f"{_type_name(base)} ({bounds})"
        if typing.get_origin(base) is list:
            inner = _type_name(typing.get_args(base)[0])
            low = high = None
            for m in meta:  # a pydantic Field(min_length=…) keeps its bounds in .metadata
                for bound in [m, *getattr(m, "metadata", [])]:
                    low = getattr(bound, "min_length", None) or low
                    high = getattr(bound, "max_length", None) or high
            if low is not None and low == high:
                return "[" + ", ".join([inner] * low) + "]"
            if low is not None and high is not None:
                return f"[{inner} × {low}–{high}]"
        return _type_name(base)
    if origin is typing.Literal:
        return " | ".join(f'`"{a}"`' if isinstance(a, str) else f"`{a}`" for a in args)
    if origin in (typing.Union, types.UnionType):
        return " | ".join(_type_name(a) for a in args)
    if origin is list:
        return f"list of {_type_name(args[0])}" if args else "list"
    if origin is dict:
        return "table"
    if annotation is type(None):
        return "none"
    if isinstance(annotation, type):
        return annotation.__name__
    return str(annotation).replace("typing.", "")


def _field_type(field) -> str:
    """A field's type; pydantic moves the bounds of a top-level ``Annotated`` into
    ``field.metadata``, so they are put back first."""
    annotation = field.annotation
    if field.metadata:
        annotation = typing.Annotated[(annotation, *field.metadata)]
    return _type_name(annotation)


def _default(field) -> str:
    if field.is_required():
        return "*required*"
    if field.default_factory is not None:
        value = field.default_factory()
        if isinstance(value, BaseModel):
            return ""
    else:
        value = field.default
    if value is None or value is PydanticUndefined:
        return "—"
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, str):
        return f'`"{value}"`'
    if isinstance(value, list):
        return "`[]`" if not value else f"`{json.dumps(value)}`"
    return f"`{value}`"


def _cell(text: str) -> str:
    """A table cell: no line breaks, the pipes escaped."""
    return (text or "").replace("|", "\\|").replace("\n", " ")


def _text(text: str) -> str:
    """A table cell of prose (a description, a help text): also ``<`` escaped, which Markdown
    would read as an HTML tag (``out/<case>``), and brackets, which it would read as reference
    links (``[horizontal, vertical] [m]``)."""
    text = (text or "").replace("&", "&amp;").replace("<", "&lt;")
    return _cell(text.replace("[", "\\[").replace("]", "\\]"))  # "[m] [-]" is no reference link


def _docstring(doc: str) -> str:
    """A model's docstring as one Markdown paragraph: reST roles and double backquotes as code,
    brackets escaped (``[sph.coulomb]: …`` would be a link definition)."""
    doc = re.sub(r":\w+:`~?([^`]+)`", r"`\1`", doc.replace("``", "`"))
    return doc.replace("[", "\\[").replace("]", "\\]").replace("\n", " ")


def _sections(model: type[BaseModel], path: str, array: bool, out: list) -> None:
    """``model``'s table (its plain keys), then its sub-tables; a model shared by several keys of
    one table (the structure's degrees of freedom) is written once for all of them."""
    leaves, nested = [], {}
    for name, field in model.model_fields.items():
        if (path, name) == ("case", "source_dir"):
            continue
        models = _models_in(field.annotation)
        if models:
            nested.setdefault(models[0], []).append((name, field))
        else:
            leaves.append((name, field))
    out.append((path, array, model, leaves, [n for n, _ in nested.get(model, [])]))
    for sub, keys in nested.items():
        names = [name for name, _ in keys]
        field = keys[0][1]
        if len(names) > 1:
            sub_path = f"{path}.<{'|'.join(names)}>" if path else f"<{'|'.join(names)}>"
        else:
            sub_path = f"{path}.{names[0]}" if path else names[0]
        _sections(sub, sub_path, _is_list(field.annotation), out)


def case_file_page() -> str:
    from sloshsph.config import Case

    sections: list = []
    _sections(Case, "", False, sections)
    lines = [
        "# Case-file reference",
        "",
        "<!-- generated by docs/hooks/generate.py from sloshsph.config.Case: edit the field descriptions there -->",
        "",
        "A case file is TOML, layered: built-in defaults < case file < `--set section.key=value` (values read as",
        "TOML; `fill.0.depth=0.1` indexes lists) < `--dx` / `--end-time`.  Unknown keys, wrong types, fluid",
        "outside the tank, `dx` larger than the tank, an explicit `dt` above the stability limit are rejected",
        "with exit status 2, the message naming the key.  `sloshsph show-config CASE` prints every key of a",
        "case with its resolved value and, above it, the description given here; its output runs as a case file.",
        "",
        "The tables below are generated from the schema in `src/sloshsph/config.py` (and the models it",
        "takes from `sloshsph.structure` and the wall treatments), one per section: `[section]` is a table,",
        "`[[section]]` an array of tables (one entry per baffle, probe, fill block …).  Units are given in",
        "brackets in each key's meaning.  See [Walls and schemes](../walls-and-schemes.md),",
        "[Three dimensions](../three-dimensions.md) and [Structures and TLDs](../structures.md) for what",
        "the options do.",
        "",
    ]
    for path, array, model, leaves, _ in sections:
        if not path:
            continue
        header = f"[[{path}]]" if array else f"[{path}]"
        lines += [f"## `{header}`", ""]
        doc = inspect.getdoc(model)
        if doc and model.__doc__ and "__doc__" not in doc and not doc.startswith(model.__name__ + "("):
            lines += [_docstring(doc), ""]
        if not leaves:
            lines += ["(sub-tables only)", ""]
            continue
        lines += ["| key | type | default | meaning |", "|---|---|---|---|"]
        for name, field in leaves:
            lines.append(f"| `{name}` | {_cell(_field_type(field))} | {_cell(_default(field))} | "
                         f"{_text(field.description)} |")
        lines.append("")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# the command line
# --------------------------------------------------------------------------------------------
def _kind(param) -> str:
    """What a parameter takes: its metavar, else its type (click's, or the annotation typer
    recorded)."""
    if getattr(param, "is_flag", False):
        return "flag"
    if getattr(param, "metavar", None):
        return param.metavar
    if getattr(param, "type", None) is not None:
        return param.type.name
    annotation = getattr(getattr(param, "type_descriptor", None), "annotation", None)
    if typing.get_origin(annotation) is list:
        annotation = typing.get_args(annotation)[0]
    return getattr(annotation, "__name__", "") if annotation is not None else ""


def _param_row(param) -> str:
    argument = param.param_type_name == "argument"
    if argument:
        name = f"`{param.name.upper()}`"
    else:
        name = ", ".join(f"`{o}`" for o in [*param.opts, *param.secondary_opts])
    kind = _kind(param)
    if param.multiple:
        kind += " (repeatable)"
    elif argument and param.nargs == -1:
        kind += " …"
    default = param.default
    if param.required:
        shown = "*required*"
    elif default is None or default in ((), []) or callable(default) or type(default).__name__ == "Sentinel" \
            or (getattr(param, "is_flag", False) and default is False):
        shown = "—"
    else:
        shown = f"`{default}`"
    return f"| {name} | {_cell(kind)} | {_cell(shown)} | {_text(getattr(param, 'help', None) or '')} |"


def cli_page() -> str:
    import typer

    from sloshsph.cli import app

    group = typer.main.get_command(app)
    ctx = group.context_class(group, info_name="sloshsph")
    lines = [
        "# Command-line reference",
        "",
        "<!-- generated by docs/hooks/generate.py from the typer app in sloshsph.cli: edit the help texts there -->",
        "",
        "Generated from the command-line application (`src/sloshsph/cli.py`); `sloshsph COMMAND --help`",
        "prints the same.",
        "",
        "```",
        group.get_help(ctx),
        "```",
        "",
        "Exit status: 0 done; 1 the simulation blew up (the message says which check failed, where and what to",
        "try; all outputs gathered so far are kept), or for `sweep` and `optimize` a run of the study failed /",
        "no trial completed within the constraints; 2 bad input (one line naming the key or the path; nothing",
        "is written then); 130 interrupted (outputs kept, the message gives the command that continues).",
        "",
    ]
    for name in group.list_commands(ctx):
        command = group.get_command(ctx, name)
        if command is None or command.hidden:
            continue
        sub = command.context_class(command, info_name=name, parent=ctx)
        lines += [f"## `sloshsph {name}`", "", _text(command.help or "").strip(), "",
                  "```", command.get_usage(sub).strip(), "```", ""]
        params = [p for p in command.get_params(sub) if p.name != "help"]
        if params:
            lines += ["| argument / option | type | default | meaning |", "|---|---|---|---|"]
            lines += [_param_row(p) for p in params]
            lines.append("")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# the built-in cases
# --------------------------------------------------------------------------------------------
def builtin_cases_page() -> str:
    from sloshsph.config import builtin_case_names, load_case_dict

    lines = ["<!-- generated by docs/hooks/generate.py from src/sloshsph/cases/*.toml -->", "",
             "Each case's own description (`[case]` of `src/sloshsph/cases/<case>.toml`), as `sloshsph cases`",
             "lists them; `sloshsph show-config CASE` prints a case in full.", "",
             "| case | description | reference |", "|---|---|---|"]
    for name in builtin_case_names():
        info = load_case_dict(name).get("case", {})
        lines.append(f"| `{name}` | {_text(info.get('description', ''))} | {_text(info.get('reference', ''))} |")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# the validation gallery
# --------------------------------------------------------------------------------------------
def _outcomes() -> list[dict]:
    from sloshsph.validation import names

    order = {name: k for k, name in enumerate(names())}
    outcomes = []
    for path in sorted((VALIDATION / "results").glob("*.json")):
        if path.stem.endswith("-quick"):
            continue
        outcomes.append(json.loads(path.read_text()))
    return sorted(outcomes, key=lambda o: (order.get(o["case"], 99), o["case"]))


def _row(check: dict) -> str:
    ref = "—" if check["reference"] is None else f"{check['reference']:.4g}"
    verdict = {True: "pass", False: "**fail**", None: "reported"}[check["ok"]]
    return (f"| {_text(check['name'])} | {check['value']:.4g} | {ref} | {_text(check['unit'])} | "
            f"{_text(check['tolerance'])} | {verdict} |")


def _counts(outcome: dict) -> str:
    judged = [c for c in outcome["checks"] if c["ok"] is not None]
    return f"{sum(bool(c['ok']) for c in judged)}/{len(judged)}"


def gallery_pages() -> dict[str, str]:
    outcomes = _outcomes()
    pages = {}
    index = [
        "<!-- generated by docs/hooks/generate.py from validation/results/*.json -->",
        "",
        "| case | what is compared | checks passed | wall time [s] |",
        "|---|---|---|---|",
    ]
    for o in outcomes:
        index.append(f"| [{o['case']}]({o['case']}.md) | {_text(o['title'])} | {_counts(o)} | "
                     f"{o['wall_seconds']:.0f} |")
    index += [f"| total | | | {sum(o['wall_seconds'] for o in outcomes):.0f} |", ""]
    pages[SUMMARY] = "\n".join(index) + "\n"
    for o in outcomes:
        source = f"validation/results/{o['case']}.json"
        lines = [f"# {o['case']}", "", f"<!-- generated by docs/hooks/generate.py from {source} -->",
                 "", f"**{o['title']}**", "", f"Reference: {o['reference']}", "",
                 f"Resolution: {o['resolution']}; wall time {o['wall_seconds']:.0f} s; checks passed {_counts(o)}.", "",
                 "| quantity | simulated | reference | unit | judged by | verdict |",
                 "|---|---|---|---|---|---|"]
        lines += [_row(c) for c in o["checks"]]
        lines.append("")
        if o.get("table"):
            lines += [o["table"], ""]
        for note in o.get("notes", []):
            lines.append(f"* {note}")
        if o.get("notes"):
            lines.append("")
        if o.get("figure"):
            lines += [f"![{o['case']}](../{o['figure']})", ""]
        pages[f"validation/{o['case']}.md"] = "\n".join(lines) + "\n"
    return pages


# --------------------------------------------------------------------------------------------
# the hook
# --------------------------------------------------------------------------------------------
def on_files(files: Files, config) -> Files:
    pages = {"reference/case-file.md": case_file_page(), "reference/cli.md": cli_page(),
             CASES: builtin_cases_page(), **gallery_pages()}
    pages["benchmarks.md"] = (ROOT / "benchmarks" / "RESULTS.md").read_text()
    _INSERTS.update({marker: pages.pop(marker) for marker in (SUMMARY, CASES)})
    for uri, content in pages.items():
        files.append(File.generated(config, uri, content=content))
    for figure in sorted((VALIDATION / "figures").glob("*.png")):
        if figure.stem.endswith("-quick"):
            continue
        files.append(File.generated(config, f"figures/{figure.name}", abs_src_path=str(figure)))
    return files


_INSERTS: dict[str, str] = {}


def on_page_markdown(markdown: str, page, config, files) -> str:
    """The hand-written pages that say so get the generated tables (the gallery's index, the
    built-in cases)."""
    for marker, content in _INSERTS.items():
        markdown = markdown.replace(marker, content)
    return markdown


def on_config(config):
    """One nav entry per validation case, after the gallery's index."""
    for entry in config["nav"] or []:
        if isinstance(entry, dict) and "Validation" in entry:
            entry["Validation"] = [{"Gallery": "validation/index.md"},
                                   *({o["case"]: f"validation/{o['case']}.md"} for o in _outcomes())]
    return config
