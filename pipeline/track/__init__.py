"""Track stage: UIC60 section, track receptances at the railhead and their state space.

The section by FE, the infinite periodic track on discrete supports, its
receptances at the railhead and their state space (paper §2.2, eq 4-5, Figs 1,
11, Tables 3-4). Actions: ``python -m pipeline track`` (pipeline/track/cli.py).
"""
