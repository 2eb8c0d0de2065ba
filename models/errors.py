"""The one exception type for bad user input."""
from __future__ import annotations


class InputError(Exception):
    """Bad user input: names the file, the key and what is allowed.

    The CLI prints ``str(err)`` and exits with code 2, never a traceback.
    """

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.key = key

    def located(self, file: str | None = None, key: str | None = None) -> InputError:
        """Return a copy with the file and/or key filled in where still missing."""
        return InputError(self.message, file=self.file or file, key=self.key or key)

    def __str__(self) -> str:
        where = ": ".join(part for part in (self.file, f"key '{self.key}'" if self.key else None) if part)
        return f"{where}: {self.message}" if where else self.message
