"""The layout keeps its promises: layers point down, imports sit at the top, every
command's Make prerequisites hold every module it runs, files and functions stay short."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline.core import deps

ROOT = Path(__file__).resolve().parents[1]

# The DAG's order: a module may import its own layer and the layers before it.
LAYERS = ["core", "geometry", "modal", "piezo", "scenarios", "track", "squeal", "acoustic",
          "report"]
MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 80
LONG_REASON = "# long:"  # a longer function states why in a comment with this prefix


def sources() -> list[Path]:
    files = sorted((ROOT / "pipeline").rglob("*.py")) + sorted((ROOT / "geometry").glob("*.py"))
    return [f for f in files if "__pycache__" not in f.parts]


def layer(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] == "geometry":
        return "geometry"
    if len(parts) >= 2 and parts[1] in LAYERS:
        return parts[1]
    return None  # pipeline itself and its dispatcher


def test_layers_point_down():
    bad = []
    for f in sources():
        me = layer(deps.module_name(f))
        if me is None:
            continue
        for other in deps.imported(f):
            them = layer(other)
            if them is not None and LAYERS.index(them) > LAYERS.index(me):
                bad.append(f"{f.relative_to(ROOT)} ({me}) imports {other} ({them})")
            if them is None and other not in ("pipeline",):
                bad.append(f"{f.relative_to(ROOT)} imports the dispatcher {other}")
    assert not bad, "\n".join(bad)


def test_imports_at_the_top():
    """Repository modules are imported at module level; a deferred third-party import
    says why on its line (``# lazy: ...``)."""
    bad = []
    for f in sources():
        text = f.read_text()
        lines = text.splitlines()
        tree = ast.parse(text)
        top = {id(n) for n in tree.body}
        top |= {id(c) for n in tree.body if isinstance(n, (ast.If, ast.Try)) for c in ast.walk(n)}
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in top:
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else [
                    node.module or "."]
                repo = getattr(node, "level", 0) > 0 or any(
                    n.split(".")[0] in deps.PACKAGES for n in names)
                line = lines[node.lineno - 1]
                if repo or "# lazy:" not in line:
                    bad.append(f"{f.relative_to(ROOT)}:{node.lineno}: {line.strip()}")
    assert not bad, "imports inside functions:\n" + "\n".join(bad)


def test_files_and_functions_are_short():
    bad = []
    for f in sources():
        text = f.read_text()
        n = len(text.splitlines())
        if n > MAX_FILE_LINES:
            bad.append(f"{f.relative_to(ROOT)}: {n} lines")
        lines = text.splitlines()
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                body = lines[node.lineno - 1: node.end_lineno]
                if length > MAX_FUNCTION_LINES and not any(LONG_REASON in b for b in body):
                    bad.append(f"{f.relative_to(ROOT)}:{node.lineno} {node.name}: {length} lines")
    assert not bad, "\n".join(bad)


def _generated() -> dict[str, set[str]]:
    out = {}
    for line in deps.render().splitlines():
        if line.startswith("SRC."):
            name, _, files = line.partition(" := ")
            out[name[4:]] = set(files.split())
    return out


# One process imports the heavy third-party packages once, then forks a child per action
# that imports only that action (its stage's cli.py and its module) and reports the
# repository files Python loaded: a fresh interpreter per action would cost seconds each.
PROBE = """
import importlib, json, os, sys
import numpy, scipy.sparse, scipy.sparse.linalg, scipy.linalg, scipy.signal, scipy.special
import skfem, meshio, gmsh, numba, psutil, dask, distributed, markdown_it
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot
import pipeline.__main__
before = set(sys.modules)
out = {}
for line in sys.stdin:
    stage, action, module = line.split()
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        importlib.import_module(f"pipeline.{stage}.cli")
        importlib.import_module(module)
        files = [getattr(m, "__file__", "") or "" for m in list(sys.modules.values())]
        os.write(w, json.dumps(files).encode())
        os._exit(0)
    os.close(w)
    with os.fdopen(r) as f:
        out[f"{stage}.{action}"] = json.loads(f.read() or "[]")
    os.waitpid(pid, 0)
print(json.dumps(out))
"""


def test_every_action_has_its_modules_as_prerequisites():
    """An independent check of the derived prerequisites: the modules Python actually
    loads for each action are all in SRC.<stage>.<action>."""
    import json

    gen = _generated()
    assert gen, "no stage defines ACTIONS"
    todo = [(s, a, m) for s, t in deps.stage_actions().items() for a, (m, _) in t.items()]
    out = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, capture_output=True,
                         text=True, check=True,
                         input="".join(f"{s} {a} {m}\n" for s, a, m in todo)).stdout
    loaded = json.loads(out)
    assert set(loaded) == {f"{s}.{a}" for s, a, _ in todo}
    bad = []
    for name, paths in loaded.items():
        assert paths, f"{name}: the probe loaded nothing"
        files = {str(Path(p).resolve().relative_to(ROOT)) for p in paths if p and any(
            Path(p).resolve().is_relative_to(ROOT / d) for d in deps.PACKAGES)}
        missing = files - gen[name]
        if missing:
            bad.append(f"{name}: {sorted(missing)}")
    assert not bad, "\n".join(bad)


def _rules(text: str):
    """Yield (prerequisite text, recipe text) of each rule of a makefile."""
    text = text.replace("\\\n", " ")
    target, recipe = None, []
    for line in text.splitlines() + [""]:
        if line.startswith("\t"):
            recipe.append(line)
            continue
        if target is not None and recipe:
            yield target, "\n".join(recipe)
        target, recipe = (line if re.match(r"^[^#=]*[^:=]:(?!=)", line) else None), []


def test_make_recipes_call_the_one_command_line_with_its_sources():
    bad = []
    files = [ROOT / "Makefile", *sorted((ROOT / "mk").rglob("*.mk"))]
    for f in files:
        for rule, recipe in _rules(f.read_text()):
            for stage, action in re.findall(r"\$\(PIPE\) (\w+) ([\w-]+)", recipe):
                if f"$(SRC.{stage}.{action})" not in rule:
                    bad.append(f"{f.name}: `{stage} {action}` without $(SRC.{stage}.{action}): "
                               f"{rule[:80]}")
            if re.search(r"-m pipeline\.", recipe) and "pipeline.core.deps" not in recipe:
                bad.append(f"{f.name}: a recipe calls a module directly: {recipe.strip()[:100]}")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("argv", [[], ["squeal"]])
def test_the_command_line_lists_what_it_can_do(argv):
    r = subprocess.run([sys.executable, "-m", "pipeline", *argv, "--help"], cwd=ROOT,
                       capture_output=True, text=True)
    assert r.returncode == 0 and ("stages:" in r.stdout or "actions:" in r.stdout)
    bad = subprocess.run([sys.executable, "-m", "pipeline", "nosuchstage"], cwd=ROOT,
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "unknown stage" in bad.stderr


def test_solves_do_not_draw():
    """Figures apart from solves: no action other than a figure action (``fig*``) loads the
    figure plumbing, so editing a figure module or the style reruns no solve."""
    gen = _generated()
    drawing = {"pipeline/core/figures.py"}
    bad = [name for name, files in gen.items()
           if not name.split(".")[1].startswith("fig") and files & drawing]
    assert not bad, f"actions that import the figure plumbing: {bad}"
    figs = [n for n in gen if n.split(".")[1].startswith("fig")]
    assert figs and all(gen[n] & drawing for n in figs)
