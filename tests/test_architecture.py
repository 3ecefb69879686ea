"""The folders keep the data flowing one way: read from the source, imports included (lazy ones too)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "tagland"
MAX_LINES = 420  # "no file over ~400 lines"


def _modules() -> dict[str, Path]:
    mods = {}
    for p in ROOT.rglob("*.py"):
        parts = p.relative_to(ROOT.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        mods[name] = p
    return mods


def _imports(path: Path, mods: dict[str, Path]) -> set[str]:
    out = set()
    for n in ast.walk(ast.parse(path.read_text())):
        if isinstance(n, ast.ImportFrom) and n.module and n.level == 0:
            out |= {f"{n.module}.{a.name}" for a in n.names if f"{n.module}.{a.name}" in mods}
            if n.module in mods:
                out.add(n.module)
        elif isinstance(n, ast.Import):
            out |= {a.name for a in n.names if a.name in mods}
    return out


MODS = _modules()
GRAPH = {m: _imports(p, MODS) for m, p in MODS.items()}


def _cycle_from(start: str) -> list[str] | None:
    stack, seen = [(start, [start])], set()
    while stack:
        node, path = stack.pop()
        for nxt in GRAPH[node]:
            if nxt == start:
                return path + [start]
            if nxt not in seen and nxt != "tagland":
                seen.add(nxt)
                stack.append((nxt, path + [nxt]))
    return None


def test_no_import_cycle():
    cycles = [c for m in MODS if m != "tagland" and (c := _cycle_from(m))]
    assert not cycles, " -> ".join(cycles[0])


@pytest.mark.parametrize("lower, upper", [
    ("tagland.sim", "tagland.companion"),  # the simulator never needs the companion computer's path
    ("tagland.companion", "tagland.sim"),  # ... nor does fly need the simulator
    ("tagland.flight", "tagland.sim"),  # the flight core sits below the three paths
    ("tagland.flight", "tagland.companion"),
    ("tagland.control", "tagland.sim"),  # the pilot knows nothing of who flies it
    ("tagland.control", "tagland.companion"),
    ("tagland.control", "tagland.flight"),
    ("tagland.vision", "tagland.sim"),
])
def test_layers(lower, upper):
    bad = sorted(f"{m} imports {t}" for m, ts in GRAPH.items() if m.startswith(lower)
                 for t in ts if t.startswith(upper))
    assert not bad, bad


def test_no_file_over_the_limit():
    long = {str(p.relative_to(ROOT.parent)): n for p in MODS.values() if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, long
