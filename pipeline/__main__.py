"""The one command line: ``python -m pipeline <stage> <action> [options]``.

``python -m pipeline`` lists the stages, ``python -m pipeline <stage>`` its
actions, ``python -m pipeline <stage> <action> --help`` the options of one.

Each stage package has a ``cli.py`` holding ``ACTIONS``, a literal dict
``{action: (module, one-line help)}``; each action module defines
``add_arguments(parser)`` and ``main(args)``. Every action names its output with
``--out`` (a file or a folder, as its help says). ``<options> --then <options>``
runs the action once per option set, in order, in one process (Make draws a figure
of both operating cases so, paying the start-up and imports once). The stage table is read, and the
action module imported, by name (importlib) on purpose: a command then imports
only its own modules, so its Make prerequisites (derived from those imports by
``pipeline.core.deps``, which also reads the ACTIONS tables) are exactly the
files it runs. Run by make, a command whose rule's prerequisites are unchanged in
content since its last successful run is not run again (pipeline.core.memo).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from pipeline.core.deps import actions
from pipeline.core.errors import PipelineError
from pipeline.core.memo import Memo

# stage: what it does (the order is the DAG's: a stage imports only earlier ones)
STAGES = {
    "modal": "meshes of the wheel(set), its modes (axisymmetric and 3D), Figs 0, 9, 10",
    "piezo": "the wheel with piezo patches: K_ij, C^S, Theta, shunts, Tables 5-8, Figs 7, 8, 12",
    "scenarios": "shunt scenarios resolved to circuits and added damping; coupled wheel + circuits",
    "track": "UIC60 section, track receptances and their state space, Figs 1, 2, 11",
    "squeal": "contact, the transient squeal model, regimes, sweeps, Figs 13, 14a, 14c, 22-24",
    "acoustic": "Rayleigh radiation: SPL at 1 m and maps, Figs 14b, 15, 20",
    "report": "the scenario comparison (Figs 16-19, 21) and the report (Markdown and HTML)",
}


def _usage() -> str:
    lines = ["usage: python -m pipeline <stage> <action> [options]", "", "stages:"]
    lines += [f"  {s:<10} {d}" for s, d in STAGES.items()]
    lines.append("\n`python -m pipeline <stage>` lists a stage's actions.")
    return "\n".join(lines)


def _stage_usage(stage: str, table: dict) -> str:
    lines = [f"usage: python -m pipeline {stage} <action> [options]", "", "actions:"]
    lines += [f"  {a:<12} {h}" for a, (_, h) in table.items()]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Dispatch to ``<stage> <action>``; a PipelineError is one line and exit code 2."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0 if argv else 2
    stage = argv.pop(0)
    if stage not in STAGES:
        print(f"error: unknown stage {stage!r}\n\n{_usage()}", file=sys.stderr)
        return 2
    table = actions(stage)
    if not argv or argv[0] in ("-h", "--help"):
        print(_stage_usage(stage, table))
        return 0 if argv else 2
    name = argv.pop(0)
    if name not in table:
        print(f"error: stage {stage} has no action {name!r}\n\n{_stage_usage(stage, table)}",
              file=sys.stderr)
        return 2
    memo = Memo.from_env([stage, name, *argv])
    if memo is not None and memo.unchanged():
        memo.keep()
        return 0
    module, help_ = table[name]
    mod = importlib.import_module(module)
    parser = argparse.ArgumentParser(prog=f"python -m pipeline {stage} {name}", description=help_,
                                     epilog=f"{THEN} <options>: run again with those options")
    mod.add_arguments(parser)
    runs = [parser.parse_args(part) for part in _split(argv)]  # all parsed before any runs
    if memo is not None:
        memo.start()
    try:
        for args in runs:
            mod.main(args)
    except PipelineError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if memo is not None:
        memo.record()
    return 0


THEN = "--then"


def _split(argv: list[str]) -> list[list[str]]:
    """Return the option sets of ``argv``, separated by :data:`THEN`."""
    parts: list[list[str]] = [[]]
    for a in argv:
        if a == THEN:
            parts.append([])
        else:
            parts[-1].append(a)
    return parts


if __name__ == "__main__":
    sys.exit(main())
