"""One exception family for everything a user can get wrong.

Every error names what is at fault (file, line, column, option, field, value) so that the
message alone is enough to fix the input; nothing should surface as a traceback from deep
inside a kernel.
"""

from __future__ import annotations

from dataclasses import dataclass


class AbsprobError(Exception):
    """Base of every error raised for bad input or a broken invariant."""


class ParameterError(AbsprobError, ValueError):
    """A parameter (option, config field, argument) is out of its range."""


@dataclass(frozen=True)
class Location:
    """Where in a text file a problem sits (1-based line and column; 0 = unknown)."""

    path: str
    line: int = 0
    column: int = 0

    def __str__(self) -> str:
        text = self.path
        if self.line:
            text += f":{self.line}"
            if self.column:
                text += f":{self.column}"
        return text


@dataclass(frozen=True)
class Problem:
    """One problem found in a file."""

    where: Location
    message: str

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"


MAX_LISTED = 51
"""The most problems a file's error lists (a map's reader keeps 50 and a line saying how many more)."""


class FileFormatError(AbsprobError, ValueError):
    """A file (map, policy, config, results) is malformed; carries every problem found."""

    def __init__(self, problems: list[Problem] | Problem | str, path: str = "<input>"):
        if isinstance(problems, str):
            problems = [Problem(Location(path), problems)]
        elif isinstance(problems, Problem):
            problems = [problems]
        self.problems: list[Problem] = list(problems)
        listed = [str(p) for p in self.problems[:MAX_LISTED]]
        if len(self.problems) > MAX_LISTED:  # a bounded message, whatever the file holds
            listed.append(f"... and {len(self.problems) - MAX_LISTED} more problems, not listed")
        super().__init__("\n".join(listed))


class MapError(FileFormatError):
    """A map file is malformed or describes an unusable domain."""


class PolicyFileError(FileFormatError):
    """A policy or library JSON file is malformed."""


class ConfigError(FileFormatError):
    """An experiment configuration is malformed."""


class ResultsError(FileFormatError):
    """A results file on disk is corrupt or belongs to another configuration."""


class BackgroundKnowledgeError(AbsprobError):
    """A ground state violates the domain class's background knowledge (a bug in a domain)."""


def interrupted(error: BaseException) -> bool:
    """Whether ``error`` is Ctrl-C: a KeyboardInterrupt, or the SystemError numba raises when a
    compiled loop returns with one pending. numba may chain several SystemErrors before it (0.68
    wraps the interrupt in five of its ``_numba_unpickle``'s and one of the dispatcher's), so
    the chain of causes is followed through SystemErrors down to the KeyboardInterrupt."""
    link: BaseException | None = error
    for _ in range(100):  # a chain this long is not numba's; a cycle cannot hold us
        if isinstance(link, KeyboardInterrupt):
            return True
        if not isinstance(link, SystemError):
            return False
        link = link.__cause__ or link.__context__
    return False
