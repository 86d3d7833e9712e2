"""Scenarios stage: shunt scenario files resolved to circuits and added damping.

Per scenario file (``params/scenarios/<name>.toml``), the circuits' R and L and the
paper's added modal damping (§4.2), and the fully coupled wheel + circuits state
space. Actions: ``python -m pipeline scenarios`` (pipeline/scenarios/cli.py).
"""
