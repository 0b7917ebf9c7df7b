"""Times a whole process, from its start to its exit, by two launchers.

    python launch.py REPS OUT COMMAND [ARG...]

runs COMMAND REPS times with each launcher, alternating between them so that both see the
same load, and prints one JSON line: the best wall time (s) per launcher, and the median.

- ``spawn``: ``os.posix_spawn`` and ``os.waitpid``, stdout to the file OUT (opened once, before
  the clock starts): what a launcher must do at the least, so that the figure is the process's.
- ``subprocess``: ``subprocess.run(COMMAND, capture_output=True)``, the launcher of the first
  comparisons (pipes for stdout and stderr, read until the process ends), kept so that the
  figures measured with it stay comparable.

Both outputs must agree (the launcher changes nothing in what the process prints) and the
process must exit 0; either failure is an error.
"""

import json
import os
import statistics
import subprocess
import sys
import time


def spawned(cmd, out_fd):
    """Wall time of one run with stdout on `out_fd` (rewound and emptied first)."""
    os.lseek(out_fd, 0, os.SEEK_SET)
    os.ftruncate(out_fd, 0)
    t0 = time.perf_counter()
    pid = os.posix_spawn(cmd[0], cmd, os.environ, file_actions=[(os.POSIX_SPAWN_DUP2, out_fd, 1)])
    _, status = os.waitpid(pid, 0)
    elapsed = time.perf_counter() - t0
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit(f"{cmd[0]} exited {code} (spawn)")
    return elapsed


def captured(cmd):
    """Wall time and stdout of one run by subprocess.run(capture_output=True)."""
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True)
    elapsed = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{cmd[0]} exited {r.returncode} (subprocess): {r.stderr.decode(errors='replace')}")
    return elapsed, r.stdout


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    reps, out, cmd = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
    if reps < 1:
        sys.exit(f"REPS = {reps}: must be >= 1")
    times = {"spawn": [], "subprocess": []}
    fd = os.open(out, os.O_RDWR | os.O_CREAT | os.O_TRUNC, 0o644)
    try:
        for _ in range(reps):
            times["spawn"].append(spawned(cmd, fd))
            t, captured_out = captured(cmd)
            times["subprocess"].append(t)
    finally:
        os.close(fd)
    with open(out, "rb") as f:
        if f.read() != captured_out:
            sys.exit(f"{cmd[0]}: the two launchers' outputs differ")
    report = {name: min(ts) for name, ts in times.items()}
    report.update({f"{name}_median": statistics.median(ts) for name, ts in times.items()})
    print(json.dumps(report))


if __name__ == "__main__":
    main()
