"""House size rules: no function body over 80 lines, no module over 400 lines.

Counts physical lines; a function's docstring is not counted. The allow-lists name each
exception and who is splitting it, so a new offender fails here and an old one is visible.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("paraxial", "mitsuba_scenes", "compare")
MAX_FUNCTION = 80
MAX_MODULE = 400

#: Functions over the limit, by "path:name", with who is splitting them.
ALLOWED_FUNCTIONS: dict[str, str] = {}
#: Modules over the limit, with who is splitting them.
ALLOWED_MODULES: dict[str, str] = {}


def _modules() -> list[Path]:
    return sorted(p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py"))


def body_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines of a function from its first statement after the docstring to its end."""
    body = node.body
    first = body[0]
    if (isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
            and isinstance(first.value.value, str)):
        if len(body) == 1:
            return 0
        first = body[1]
    return node.end_lineno - first.lineno + 1


def long_functions() -> dict[str, int]:
    """``{"path:name": body lines}`` of every function over :data:`MAX_FUNCTION`."""
    out = {}
    for path in _modules():
        rel = path.relative_to(ROOT).as_posix()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = body_lines(node)
                if n > MAX_FUNCTION:
                    out[f"{rel}:{node.name}"] = n
    return out


def long_modules() -> dict[str, int]:
    """``{path: lines}`` of every module over :data:`MAX_MODULE`."""
    out = {}
    for path in _modules():
        n = len(path.read_text(encoding="utf-8").splitlines())
        if n > MAX_MODULE:
            out[path.relative_to(ROOT).as_posix()] = n
    return out


def test_the_scan_counts_a_long_function_without_its_docstring():
    src = "def f():\n    '''doc\n    more'''\n" + "    x = 1\n" * 81
    node = ast.parse(src).body[0]
    assert body_lines(node) == 81


def test_no_new_function_over_80_lines():
    offenders = {k: v for k, v in long_functions().items() if k not in ALLOWED_FUNCTIONS}
    assert offenders == {}, f"functions over {MAX_FUNCTION} lines: {offenders}"


def test_no_new_module_over_400_lines():
    offenders = {k: v for k, v in long_modules().items() if k not in ALLOWED_MODULES}
    assert offenders == {}, f"modules over {MAX_MODULE} lines: {offenders}"
