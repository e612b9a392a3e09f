"""No function of the Python package is longer than 60 lines (small functions named after what they own)."""

import ast
from pathlib import Path

from s2m import paths

LIMIT = 60


def test_no_function_is_over_60_lines():
    long = []
    for f in sorted((paths.repo() / "export" / "s2m").rglob("*.py")):
        for node in ast.walk(ast.parse(f.read_text(), filename=str(f))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > LIMIT:
                    long.append(f"{Path(f).relative_to(paths.repo())}:{node.lineno} {node.name} ({n} lines)")
    assert long == []
