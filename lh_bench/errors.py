"""User-facing errors: one clear line, a specific exit code, no traceback unless --debug."""


class LhBenchError(Exception):
    """An error the CLI reports as one line. ``exit_code``: 1 = failed check, 2 = bad input/usage."""

    def __init__(self, message: str, exit_code: int = 2):
        super().__init__(message)
        self.exit_code = exit_code


def one_line(exc: BaseException) -> str:
    """``ExcType: message`` collapsed to one line (the message's lines joined by ' | ')."""
    msg = " | ".join(part.strip() for part in str(exc).splitlines() if part.strip())
    return f"{type(exc).__name__}: {msg}" if msg else type(exc).__name__
