"""Shared pieces every stage uses: results with provenance (io), validated parameter
files (params), errors, progress, the file contracts between stages (contracts),
materials, sparse eigen-solvers (linalg), weak forms (forms), the process pool and
BLAS thread control (parallel), signal helpers, figure style and saving (figures),
the repository's paths, and the Make prerequisites derived from imports (deps).
"""
