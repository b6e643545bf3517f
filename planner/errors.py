"""Error types for input a user wrote (files, command-line values, configurations)."""

from __future__ import annotations


class InputError(ValueError):
    """Bad input, reported as ``source: field: problem`` in one line.

    ``source`` is a file path or a short description (``--platform``); ``field`` is a
    dotted path into the input (``bases[1].contacts``) or empty.
    """

    def __init__(self, source: str, field: str, problem: str):
        self.source = str(source)
        self.field = field
        self.problem = problem
        parts = [p for p in (self.source, field, problem) if p]
        super().__init__(": ".join(parts))


class RankDeficientError(InputError):
    """The wrench matrix has rank < n at the requested configuration."""
