"""Where the repository's own input files live (the default parameter files)."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]  # the repository
PARAMS = ROOT / "params"  # the default parameter files
