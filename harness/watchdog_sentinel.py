"""The watchdog's sentinel: a separate process that ends a run stuck in an agent call (see harness/watchdog.py).

Run as ``python -I -S watchdog_sentinel.py FD PID WAIT``: ``FD`` the shared memory the run process publishes its
armed deadline in, ``PID`` the run process, ``WAIT`` the seconds past a deadline after which it acts. It uses the
standard library only (it starts in milliseconds and imports nothing of lh-bench) and ends when its stdin closes,
which happens when the run process ends, however it ends.

Acting: SIGKILL to the run process; then, in its run directory (if it has one yet), an ``error`` event appended to
``events.jsonl`` and ``results.json``'s status set to ``failed`` (as ``RunDir.mark_stopped`` does), and the one line
on stderr.
"""

import json
import mmap
import os
import select
import signal
import struct
import sys
import time

SHM_SIZE = 8192
MSG_AT = 24
DIR_AT = MSG_AT + 1024 + 4
TICK = 0.25


def read_state(shm):
    """(deadline, message, run dir) from a consistent snapshot of the shared memory, or None while it changes."""
    seq = struct.unpack_from("<Q", shm, 0)[0]
    deadline, n = struct.unpack_from("<dI", shm, 8)
    message = bytes(shm[MSG_AT : MSG_AT + n]).decode("utf-8", "replace")
    m = struct.unpack_from("<I", shm, DIR_AT - 4)[0]
    run_dir = os.fsdecode(bytes(shm[DIR_AT : DIR_AT + m]))
    if seq % 2 or struct.unpack_from("<Q", shm, 0)[0] != seq:
        return None
    return seq, deadline, message, run_dir


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def atomic_write(path, text):
    tmp = f"{path}.tmp-{os.getpid()}"
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError:
        try:
            os.unlink(tmp)
        except OSError:
            pass


def mark_failed(run_dir, line):
    event = {"event": "error", "message": line, "exit_code": 1, "time": round(time.time(), 3)}
    events = os.path.join(run_dir, "events.jsonl")
    try:
        if os.path.exists(os.path.join(run_dir, "manifest.json")):
            with open(events, "a", encoding="utf-8") as fh:
                fh.write(json.dumps(event) + "\n")
    except OSError:
        pass
    results = os.path.join(run_dir, "results.json")
    try:
        with open(results, encoding="utf-8") as fh:
            data = json.load(fh)
    except (OSError, ValueError, RecursionError):
        return
    if isinstance(data, dict) and data.get("status") != "complete":
        data["status"] = "failed"
        data["error"] = {"message": line, "exit_code": 1}
        atomic_write(results, json.dumps(data, indent=1) + "\n")


def act(pid, message, run_dir):
    os.kill(pid, signal.SIGKILL)
    for _ in range(200):
        if not alive(pid):
            break
        time.sleep(0.05)
    line = f"{message}; the process was stuck in compiled code and was killed"
    if run_dir:
        mark_failed(run_dir, line)
        line += f" (run directory {run_dir} is resumable with --resume)"
    os.write(2, f"lh-bench: error: {line}\n".encode("utf-8", "replace"))


def main(argv):
    fd, pid, wait = int(argv[1]), int(argv[2]), float(argv[3])
    shm = mmap.mmap(fd, SHM_SIZE, access=mmap.ACCESS_READ)
    suspect = None
    while True:
        ready, _, _ = select.select([sys.stdin], [], [], TICK)
        if ready and not os.read(sys.stdin.fileno(), 4096):
            return 0  # the run process closed the pipe: it ended
        if not alive(pid):
            return 0
        state = read_state(shm)
        if state is None:
            continue
        seq, deadline, message, run_dir = state
        if deadline <= 0 or time.monotonic() < deadline + wait:
            suspect = None
            continue
        if suspect != seq:  # look again one tick later: the same call, still past its time
            suspect = seq
            continue
        act(pid, message, run_dir)
        return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
