"""Shared pieces every stage uses.

Results with provenance (io), validated parameter files (params), errors,
progress, the file contracts between stages (contracts), materials, sparse
eigensolvers (linalg), weak forms (forms), the process pool and BLAS thread
control (parallel), signal helpers, figure style and saving (figures), the
repository's paths, the Make prerequisites derived from imports (deps) and the
comparison of two results trees (compare).
"""
