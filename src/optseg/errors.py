"""One error type for bad input, so the CLI can print a single clear line and exit 2."""
from __future__ import annotations


class InputError(ValueError):
    """Bad user input, located as precisely as known: file, row (1-based data row) and column."""

    def __init__(self, message: str, path=None, row: int | None = None, column: str | None = None):
        self.path, self.row, self.column, self.reason = path, row, column, message
        where = [str(path)] if path is not None else []
        if row is not None:
            where.append(f"row {row}")
        if column is not None:
            where.append(f"column '{column}'")
        super().__init__(f"{', '.join(where)}: {message}" if where else message)
