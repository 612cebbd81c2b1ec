"""Sub-commands of the absprob command line, one module each (found by absprob.cli)."""


def plural(n: int, word: str, many: str | None = None) -> str:
    """"1 corridor", "2 corridors" (``many`` for irregular plurals)."""
    return f"{n} {word if n == 1 else many or word + 's'}"
