"""Exceptions that the command lines turn into one-line messages."""


class PipelineError(Exception):
    """Base class: a user-facing error with a one-line message."""


class ParameterError(PipelineError):
    """A parameter file is malformed, incomplete or physically impossible."""


class ResultError(PipelineError):
    """A result file is missing, truncated, corrupted or stale."""
