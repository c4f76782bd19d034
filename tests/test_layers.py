"""The house: one namespace, rooms whose imports only run down, benchmarks that share code through the library."""

import ast
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _imports(path: pathlib.Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


# the rooms from the bottom up: a module imports only its own room and rooms below it (equal ranks: neither)
RANK = {"assets": 0, "cpg": 1, "envs": 2, "perception": 2, "transfer": 3, "robots": 4, "robot_learning": 5,
        "drawing": 6, "studies": 7, "web": 8, "scripts": 9}  # fmt: skip


def _rooms_imported(path: pathlib.Path) -> set[str]:
    """The cpgdraw rooms a module imports (`from cpgdraw import X` and `cpgdraw.X...`), and any old top-level name."""
    rooms = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module == "cpgdraw":
            rooms |= {a.name for a in node.names}
            continue
        names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
        names += [node.module] if isinstance(node, ast.ImportFrom) and node.module else []
        for name in names:
            parts = name.split(".")
            if parts[0] in RANK:
                rooms.add(f"top-level {name}")  # outside the namespace: it would resolve to whatever is installed
            elif parts[0] == "cpgdraw" and len(parts) > 1:
                rooms.add(parts[1])
    return rooms


def test_every_import_runs_down_the_rooms_inside_one_namespace():
    for room, rank in RANK.items():
        for path in (ROOT / room).glob("*.py"):
            up = {r for r in _rooms_imported(path) if r != room and RANK.get(r, 99) >= rank}
            assert not up, f"{path.relative_to(ROOT)} imports {up} (rank {rank})"
    for path in (ROOT / "cpg").glob("*.py"):
        assert "mujoco" not in {m.split(".")[0] for m in _imports(path)}, path  # the CPG knows nothing of MuJoCo
    for path in (ROOT / "scripts").glob("*.py"):
        assert "cpgdraw.scripts.cli" not in _imports(path), f"{path.name} imports scripts.cli"


def test_benchmarks_share_code_through_the_library_only():
    """A benchmark or experiment (`python benchmarks/X.py`) reads top to bottom: it imports no other benchmark
    and nothing of the command line's own modules."""
    names = {p.stem for p in (ROOT / "benchmarks").glob("*.py")}
    for path in (ROOT / "benchmarks").glob("*.py"):
        imported = _imports(path)
        bad = {m for m in imported if m.startswith("cpgdraw.scripts") or m.split(".")[0] in names | set(RANK)}
        assert not bad, f"benchmarks/{path.name} imports {bad}"
    assert not [p for p in (ROOT / "scripts").glob("*.py") if p.stem.startswith(("bench_", "eval_", "fuzz"))]
