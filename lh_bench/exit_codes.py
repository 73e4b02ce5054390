"""Exit codes of the ``lh-bench`` command line, and the one line that any exception becomes.

==== ============== ==============================================================================================
code name           meaning
==== ============== ==============================================================================================
0    OK             the command did what it was asked
1    AGENT_FAILURE  an agent misbehaved (raised, returned a bad action, ran past ``--timeout``, called
                    ``sys.exit``, its state could not be checkpointed), or a check found a failure (``compare``,
                    ``baseline check``, ``check agent``, failed sweep cells)
2    BAD_INPUT      the command line, a task / sweep / pool file, an agent spec or a run directory cannot be used
                    as given (the line names the file and field, or the argument)
3    ENVIRONMENT    the machine: no space left, a file that cannot be written, out of memory, a device that is not
                    there, a budget that needs more memory than the machine has
4    INTERNAL_ERROR a bug in lh-bench (``--debug`` shows the traceback)
130  INTERRUPTED    Ctrl-C (SIGINT)
143  TERMINATED     SIGTERM
==== ============== ==============================================================================================

:func:`classify` maps an exception to ``(code, one line)``; the command line prints ``lh-bench: error: LINE``.
"""

from __future__ import annotations

import errno

from .errors import LhBenchError, one_line

OK = 0
AGENT_FAILURE = 1
BAD_INPUT = 2
ENVIRONMENT = 3
INTERNAL_ERROR = 4
INTERRUPTED = 130
TERMINATED = 143

TABLE = (
    (OK, "ok"),
    (AGENT_FAILURE, "an agent misbehaved, or a check failed"),
    (BAD_INPUT, "bad input: arguments, task / sweep / pool files, agent specs, run directories"),
    (ENVIRONMENT, "the environment: disk, memory, device"),
    (INTERNAL_ERROR, "an internal error of lh-bench"),
    (INTERRUPTED, "interrupted (SIGINT)"),
    (TERMINATED, "terminated (SIGTERM)"),
)


class EnvironmentFailure(LhBenchError):
    """The machine cannot do what was asked (disk, memory, device); exit code 3."""

    def __init__(self, message: str):
        super().__init__(message, ENVIRONMENT)


class Terminated(BaseException):
    """Raised by the SIGTERM handler of a run, so that the run is marked interrupted before the process ends
    (a BaseException: ``except Exception`` in an agent does not stop it)."""


def describe_os_error(exc: OSError) -> str:
    """``PATH: cannot write: No space left on device`` style text of an OSError."""
    what = exc.strerror or str(exc) or type(exc).__name__
    hint = ""
    if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
        hint = "; free some space (or raise the quota / file size limit)"
    where = f"{exc.filename}: " if exc.filename else ""
    return f"{where}{what}{hint}"


def classify(exc: BaseException) -> tuple[int, str]:
    """(exit code, one line) for an exception that ended a command."""
    if isinstance(exc, LhBenchError):
        return exc.exit_code, " ".join(str(exc).split())
    if isinstance(exc, KeyboardInterrupt):
        return INTERRUPTED, "interrupted"
    if isinstance(exc, Terminated):
        return TERMINATED, "terminated (SIGTERM)"
    if isinstance(exc, MemoryError):
        return ENVIRONMENT, "out of memory (MemoryError); use a smaller budget or free memory"
    if isinstance(exc, OSError):
        return ENVIRONMENT, describe_os_error(exc)
    return INTERNAL_ERROR, f"internal error: {one_line(exc)} (a bug in lh-bench; --debug shows the traceback)"
