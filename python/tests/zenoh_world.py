"""Real processes for the zenoh tests: an env-server, a recorder and Rust
agents from EMPATHY_BIN_DIR, and Python agents (``python -m
empathy_runtime agent``), each its own process on loopback."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import uuid
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def world_id(prefix: str) -> str:
    return f"{prefix}-{uuid.uuid4().hex[:8]}"


class Procs:
    """Processes started for one test, stopped (SIGKILL) at its end."""

    def __init__(self, tmp: Path, bin_dir: Path):
        self.tmp, self.bin_dir, self.procs = tmp, bin_dir, {}

    def spawn(self, name, argv, cwd=None):
        out = open(self.tmp / f"{name}.log", "w")
        p = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, cwd=cwd)
        self.procs[name] = p
        return p

    def rust(self, name, binary, *args):
        return self.spawn(name, [str(self.bin_dir / binary), *map(str, args)])

    def python_agent(self, name, *args, cwd=EXAMPLES):
        return self.spawn(name, [sys.executable, "-m", "empathy_runtime", "agent", *map(str, args)], cwd=cwd)

    def wait(self, name, timeout=180):
        try:
            return self.procs[name].wait(timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"{name} still running after {timeout} s:\n{self.log(name)}")

    def log(self, name) -> str:
        return (self.tmp / f"{name}.log").read_text(errors="replace")

    def wait_for_log(self, name, text, timeout=60):
        until = time.monotonic() + timeout
        while time.monotonic() < until:
            if text in self.log(name):
                return
            if self.procs[name].poll() is not None:
                break
            time.sleep(0.05)
        raise AssertionError(f"{name} never logged {text!r}:\n{self.log(name)}")

    def kill(self, name):
        p = self.procs[name]
        if p.poll() is None:
            p.send_signal(signal.SIGKILL)
            p.wait()

    def stop_all(self):
        for name in list(self.procs):
            self.kill(name)
