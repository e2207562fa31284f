"""A codebase the next engineer can read in an afternoon: no source file over
600 lines, no function over 80 (docs/architecture.md). Generated tables are
the only exception (EXEMPT)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DIRS = ("include", "src", "python", "tests", "bench", "examples")
MAX_FILE, MAX_FUNCTION = 600, 80
EXEMPT: set = {"include/rtsss/thin_slab_data.h",  # generated tables, by path relative to the root
               "include/rtsss/albedo_map_rough_data.h"}


def sources(suffixes):
    for d in DIRS:
        for p in sorted((ROOT / d).rglob("*")):
            if p.suffix in suffixes and "__pycache__" not in p.parts and str(p.relative_to(ROOT)) not in EXEMPT:
                yield p


def python_functions(text: str):
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node.name, node.lineno, node.end_lineno - node.lineno + 1


_CONTROL = re.compile(r"^\s*(if|for|while|switch|catch|do|else|return|case)\b|=\s*$|\[[^\]]*\]\s*\(.*\)\s*(mutable\s*)?"
                      r"(->\s*[\w:<>]+\s*)?$")
_SIGNATURE = re.compile(r"\)\s*(const\s*)?(noexcept\s*)?(override\s*)?(->\s*[\w:<>\s,*&]+)?\s*(:\s*[^{};]*)?$")


def strip_cpp(text: str) -> str:
    """Comments and string/char literals blanked out, line structure kept."""
    def blank(m):
        return re.sub(r"[^\n]", " ", m.group(0))
    return re.sub(r'//[^\n]*|/\*.*?\*/|"(\\.|[^"\\\n])*"|\'(\\.|[^\'\\\n])*\'', blank, text, flags=re.S)


def cpp_functions(text: str):
    """(name, first line, lines) of every function body at namespace or class
    scope: a brace whose header (the text since the last ; { or }) ends like
    a signature and is not a control statement, a lambda or an initialiser."""
    src = strip_cpp(text)
    stack = []  # (is_function, header start offset)
    last = 0
    for i, ch in enumerate(src):
        if ch == "{":
            header = src[last:i]
            inside_function = any(f for f, _ in stack)
            h = " ".join(header.split())
            is_fn = (not inside_function and bool(_SIGNATURE.search(h)) and not _CONTROL.search(h)
                     and not re.match(r"^\s*(struct|class|union|enum|namespace)\b", h))
            stack.append((is_fn, last + len(header) - len(header.lstrip())))
            last = i + 1
        elif ch == "}":
            if stack:
                is_fn, start = stack.pop()
                if is_fn:
                    first = src.count("\n", 0, start) + 1
                    name = re.findall(r"([~\w:]+)\s*\(", src[start:i])
                    yield (name[0] if name else "?"), first, src.count("\n", 0, i) + 1 - first + 1
            last = i + 1
        elif ch == ";":
            last = i + 1


def test_cpp_function_finder_finds_functions():
    """The heuristic must see long functions, or the test below could never fail."""
    body = "\n".join(["    x += 1;"] * 90)
    text = (f"namespace a {{\nstruct S {{\n  int f(int x) const {{\n{body}\n    return x;\n  }}\n}};\n"
            f"template <class T>\nRTSSS_HD T g(T y,\n        int z) {{\n  if (y) {{ z = 1; }}\n"
            f"  auto l = [&](int q) {{ return q; }};\n  return y;\n}}\n}}\n")
    found = {n: ln for n, _, ln in cpp_functions(text)}
    assert found["f"] == 93 and found["g"] == 7 and "l" not in found and "if" not in found


@pytest.mark.parametrize("path", list(sources((".py", ".h", ".cpp", ".cu"))), ids=lambda p: str(p.relative_to(ROOT)))
def test_file_and_function_length(path):
    text = path.read_text(encoding="utf-8")
    n = len(text.splitlines())
    assert n <= MAX_FILE, f"{path.relative_to(ROOT)} has {n} lines (at most {MAX_FILE}): split it by concept"
    funcs = python_functions(text) if path.suffix == ".py" else cpp_functions(text)
    long = [(name, line, ln) for name, line, ln in funcs if ln > MAX_FUNCTION]
    assert not long, f"{path.relative_to(ROOT)}: functions over {MAX_FUNCTION} lines: {long}"


def call_arguments(text: str):
    """(name, argument text) of every call f(...) in `text`, parentheses matched."""
    for m in re.finditer(r"([A-Za-z_]\w*)\s*\(", text):
        depth, i = 1, m.end()
        while i < len(text) and depth:
            depth += {"(": 1, ")": -1}.get(text[i], 0)
            i += 1
        yield m.group(1), text[m.end():i - 1]


def test_no_call_draws_twice_from_the_sampler():
    """C++ leaves the evaluation order of a call's arguments open: f(rng.next(), rng.next())
    draws in one order under g++ and another under nvcc, and the CPU and GPU backends
    then trace different paths from the same seed. Each draw is its own statement."""
    assert [n for n, a in call_arguments("f(rng.next(), g(2), rng.next())") if a.count("rng.next()") > 1] == ["f"]
    bad = []
    for p in sources((".h", ".cpp", ".cu")):
        text = strip_cpp(p.read_text())
        for name, args in call_arguments(text):
            if name != "next" and args.count("rng.next()") > 1:
                bad.append(f"{p.relative_to(ROOT)}: {name}({' '.join(args.split())[:60]})")
    assert not bad, f"several rng.next() in one call: {bad}"


def test_architecture_doc_names_every_core_file():
    """docs/architecture.md (under 150 lines) says where every file of the core and the
    backends belongs, so a new file comes with its line there."""
    doc = (ROOT / "docs" / "architecture.md").read_text()
    assert len(doc.splitlines()) < 150
    missing = []
    for d in ("src/render", "src/cuda"):
        for p in sorted((ROOT / d).iterdir()):
            stem = p.name.split(".")[0]
            if not re.search(rf"`{re.escape(p.name)}`|`{re.escape(stem)}[.*]|{re.escape(stem)}\.\*|{re.escape(stem)}_\*",
                             doc):
                missing.append(str(p.relative_to(ROOT)))
    assert not missing, f"docs/architecture.md does not place: {missing}"
