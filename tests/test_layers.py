"""The house: ``spacesim/`` is layered subpackages, and a lower layer never imports a higher one.

The order (docs/design.md, "The house"): the GL-free model
``core < seed < sky < galaxy < deepsky < solar < nav < flight``, then the GL side ``gpu < window < render``,
then ``app``, then ``bench``. Imports inside functions count too:
a function-level import is still a dependency.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "spacesim"
LAYERS = ("core", "seed", "sky", "galaxy", "deepsky", "solar", "nav", "flight", "gpu", "window", "render", "app",
          "bench")
#: the layers that must work without OpenGL or a window system
GL_FREE = LAYERS[: LAYERS.index("flight") + 1]
GL_MODULES = ("moderngl", "glfw")


def _modules() -> dict[str, Path]:
    """Every module of the package by dotted name below ``spacesim`` (``sky.stars``)."""
    out = {}
    for p in sorted(SRC.rglob("*.py")):
        rel = p.relative_to(SRC).with_suffix("")
        out[".".join(rel.parts)] = p
    return out


def _imports(path: Path) -> set[str]:
    """The absolute module names a file imports, at the top or inside a function."""
    tree = ast.parse(path.read_text())
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
            if node.module == "spacesim" or (node.module.count(".") == 1 and node.module.startswith("spacesim.")):
                out |= {f"{node.module}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return out


def _layer(dotted: str) -> str:
    return dotted.split(".")[0]


def test_spacesim_holds_no_top_level_modules_but_the_entry_points() -> None:
    top = {p.name for p in SRC.glob("*.py")}
    assert top == {"__init__.py", "__main__.py"}
    packages = {p.name for p in SRC.iterdir() if p.is_dir() and (p / "__init__.py").is_file()}
    assert packages <= set(LAYERS), packages - set(LAYERS)


@pytest.mark.parametrize("module", sorted(m for m in _modules() if "." in m))
def test_no_module_imports_a_higher_layer(module: str) -> None:
    own = LAYERS.index(_layer(module))
    for name in _imports(_modules()[module]):
        if not name.startswith("spacesim.") or name.startswith("spacesim.__"):
            continue  # the package's own attributes (__version__) belong to no layer
        other = _layer(name.removeprefix("spacesim."))
        assert other in LAYERS, f"{module} imports {name}, outside every layer"
        assert LAYERS.index(other) <= own, f"{module} ({_layer(module)}) imports {name} ({other}), a higher layer"


@pytest.mark.parametrize("module", sorted(m for m in _modules() if _layer(m) in GL_FREE))
def test_the_model_layers_import_no_gl(module: str) -> None:
    names = _imports(_modules()[module])
    assert not {n for n in names if n.split(".")[0] in GL_MODULES}, module


def test_no_cycle_between_modules() -> None:
    """Not even through a function-level import: a cycle would make two modules one."""
    mods = _modules()
    graph: dict[str, set[str]] = {}
    for m, p in mods.items():
        deps = set()
        for name in _imports(p):
            if name.startswith("spacesim."):
                d = name.removeprefix("spacesim.")
                while d and d not in mods:
                    d = d.rpartition(".")[0]
                if d and d != m and not m.startswith(d + ".") and d.count(".") >= 1:
                    deps.add(d)
        graph[m] = deps
    state: dict[str, int] = {}

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for d in graph[m]:
            if state.get(d) == 1:
                pytest.fail("import cycle: " + " -> ".join([*path[path.index(d):], d]))
            if d not in state:
                visit(d, [*path, d])
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [m])


def test_test_files_have_unique_names() -> None:
    """tests/ is no package, so pytest imports each test file by its name: two of one name cannot both run."""
    names = [p.name for p in (SRC.parent / "tests").rglob("test_*.py")]
    assert len(names) == len(set(names)), sorted(n for n in names if names.count(n) > 1)
