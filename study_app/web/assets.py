"""The browser code and page templates that ship inside the package.

``static/`` holds the page's JavaScript and CSS (put into viser's ``index.html`` by
`study_app.web.client`), ``templates/`` the Jinja2 templates of every page (autoescaped: any
string from outside, protocol wording, items, ids, is escaped unless a template says
otherwise). Both are read with `importlib.resources`, so an installed wheel has them too
(``pyproject.toml`` lists them as package data).
"""

from __future__ import annotations

from functools import cache, lru_cache
from importlib import resources

import jinja2
from markupsafe import Markup, escape


@cache
def static_text(name: str) -> str:
    """The text of ``study_app/static/<name>``."""
    return resources.files("study_app").joinpath("static", name).read_text(encoding="utf-8")


def _template_source(name: str) -> str:
    return resources.files("study_app").joinpath("templates", name).read_text(encoding="utf-8")


def paragraphs(text) -> Markup:
    """Plain text (a protocol's wording) to HTML: blank lines split paragraphs; the line breaks
    inside a paragraph are YAML's wrapping, not the author's, so they become spaces; a
    paragraph whose lines all start with "- " or "* " is a bulleted list."""
    out = []
    for para in str(text).replace("\r\n", "\n").split("\n\n"):
        lines = [ln.strip() for ln in para.strip().split("\n") if ln.strip()]
        if not lines:
            continue
        if all(ln[:2] in ("- ", "* ") for ln in lines):
            out.append(Markup("<ul>") + Markup("").join(Markup("<li>%s</li>") % ln[2:].strip() for ln in lines) + Markup("</ul>"))
        else:
            out.append(Markup("<p>%s</p>") % " ".join(lines))
    return Markup("").join(out)


@lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(_template_source),
        autoescape=True,
        trim_blocks=True,
        lstrip_blocks=True,
        undefined=jinja2.StrictUndefined,
    )
    env.filters["paragraphs"] = paragraphs
    return env


def render(template: str, **context) -> str:
    """``templates/<template>`` rendered with ``context``."""
    return environment().get_template(template).render(**context)


__all__ = ["Markup", "escape", "paragraphs", "render", "static_text"]
