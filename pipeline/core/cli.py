"""Shared command-line plumbing: one-line errors and exit code 2 for user errors."""

from __future__ import annotations

import sys
from collections.abc import Callable

from pipeline.core.errors import PipelineError


def run(entry: Callable[[list[str] | None], object], argv: list[str] | None = None) -> int:
    """Call a stage's ``cli(argv)``; print a ``PipelineError`` as one line and return 2."""
    try:
        entry(argv)
    except PipelineError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0
