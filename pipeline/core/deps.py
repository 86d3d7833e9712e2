"""Make prerequisites derived from the imports: ``python3 -m pipeline.core.deps OUT``.

For every action of every stage (the ACTIONS table of ``pipeline/<stage>/cli.py``)
this writes the Make variable ``SRC.<stage>.<action>``: the source files that
action runs, i.e. the dispatcher, the stage's cli.py, the action module and
everything they import from ``pipeline`` and ``geometry``, transitively
(package ``__init__.py`` files included), and the data files those modules
declare they read (a module-level ``DATA_FILES``). Stage rules list ``$(SRC.<stage>.<action>)``
as prerequisites, so editing a module reruns exactly the commands that import
it: a figure module only its figure.

Standard library only (it runs before the virtual environment exists); the
file is rewritten only when its content changes, so Make does not restart.
"""

from __future__ import annotations

import ast
import hashlib
import sys
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("pipeline", "geometry")


def module_file(name: str) -> Path | None:
    """Return the file of module ``name`` in this repository, or None."""
    base = ROOT.joinpath(*name.split("."))
    if base.with_suffix(".py").is_file():
        return base.with_suffix(".py")
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    return None


def module_name(path: Path) -> str:
    """Return the dotted name of a module file of this repository."""
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


@cache
def _tree(path: Path) -> ast.Module:
    """Return the parsed module (each file is parsed once per run)."""
    return ast.parse(path.read_text(), filename=str(path))


@cache
def module_file_cached(name: str) -> Path | None:
    """Return :func:`module_file` of ``name``, remembered."""
    return module_file(name)


@cache
def imported(path: Path) -> frozenset[str]:
    """Return the repository modules that ``path`` imports (anywhere in the file)."""
    me = module_name(path)
    pkg = me if path.name == "__init__.py" else me.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(_tree(path)):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[: len(base) - node.level + 1]
                head = ".".join(base + ([node.module] if node.module else []))
            else:
                head = node.module or ""
            names = [head] + [f"{head}.{a.name}" for a in node.names]
        else:
            continue
        for name in names:
            if name.split(".")[0] not in PACKAGES:
                continue
            parts = name.split(".")
            for i in range(1, len(parts) + 1):  # a.b.c imports a, a.b and a.b.c
                if module_file_cached(".".join(parts[:i])) is not None:
                    out.add(".".join(parts[:i]))
    return frozenset(out)


def data_files(path: Path) -> list[Path]:
    """Return the data files a module declares it reads.

    They are its module-level literal ``DATA_FILES = ("params/....toml", ...)`` (paths
    relative to the repository).
    """
    for node in _tree(path).body:
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "DATA_FILES" for t in node.targets
        ):
            return [ROOT / f for f in ast.literal_eval(node.value)]
    return []


def closure(modules: list[str]) -> list[Path]:
    """Return the files of ``modules`` and of everything they import, transitively.

    The data files those modules declare (``DATA_FILES``) are included.
    """
    todo, seen = list(modules), set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        parts = name.split(".")
        todo += [".".join(parts[:i]) for i in range(1, len(parts))]
        f = module_file(name)
        if f is None:
            raise SystemExit(f"error: module {name} named in an ACTIONS table does not exist")
        todo += sorted(imported(f) - seen)
    files = {module_file(n) for n in seen}
    return sorted(files | {d for f in files for d in data_files(f)})


def actions(stage: str) -> dict[str, tuple[str, str]]:
    """Return the ACTIONS table of ``pipeline/<stage>/cli.py``, read without importing it."""
    path = ROOT / "pipeline" / stage / "cli.py"
    for node in ast.parse(path.read_text(), filename=str(path)).body:
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "ACTIONS" for t in node.targets
        ):
            return ast.literal_eval(node.value)
    raise SystemExit(f"error: {path.relative_to(ROOT)} defines no ACTIONS table")


def stage_actions() -> dict[str, dict[str, tuple[str, str]]]:
    """Return {stage: ACTIONS} for every stage package that has a cli.py."""
    return {f.parent.name: actions(f.parent.name)
            for f in sorted((ROOT / "pipeline").glob("*/cli.py")) if f.parent.name != "core"}


def render() -> str:
    """Return the Make text: one SRC.<stage>.<action> variable per action."""
    lines = ["# generated by pipeline/core/deps.py from the imports; do not edit"]
    for stage, table in stage_actions().items():
        for action, (module, _) in table.items():
            files = closure(["pipeline.__main__", f"pipeline.{stage}.cli", module])
            rel = " ".join(str(f.relative_to(ROOT)) for f in files)
            lines.append(f"SRC.{stage}.{action} := {rel}")
    return "\n".join(lines) + "\n"


def fingerprint() -> str:
    """Return a digest of every source file's path, size and modification time.

    When it is the one recorded in the output, nothing can have changed and nothing
    is parsed.
    """
    h = hashlib.sha256()
    for f in sorted([*ROOT.glob("pipeline/**/*.py"), *ROOT.glob("geometry/*.py")]):
        st = f.stat()
        h.update(f"{f.relative_to(ROOT)} {st.st_size} {st.st_mtime_ns}\n".encode())
    return h.hexdigest()


def main(argv: list[str]) -> int:
    """Write the variables to argv[0] when the sources changed.

    Otherwise it returns in a fraction of a second: make runs this on every invocation.
    """
    out = Path(argv[0])
    stamp = f"# sources {fingerprint()}"
    if out.exists() and out.read_text().split("\n", 2)[1:2] == [stamp]:
        return 0
    lines = render().split("\n", 1)
    text = f"{lines[0]}\n{stamp}\n{lines[1]}"
    if not out.exists() or out.read_text() != text:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(out.name + ".part")
        tmp.write_text(text)
        tmp.replace(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
