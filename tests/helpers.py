"""What tests share: the CLI in a subprocess or in this process, `serve-naoqi` in a subprocess, and a benchmark
script loaded as a module."""

from __future__ import annotations

import contextlib
import importlib.util
import io
import os
import subprocess
import sys
import time
import traceback
from pathlib import Path
from types import ModuleType, SimpleNamespace

ENV = {**os.environ, "MUJOCO_GL": "egl"}
BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def cpgdraw(*args, cwd=None, timeout: float = 300, fresh: bool = False) -> SimpleNamespace:
    """`cpgdraw ARGS` (returncode, stdout, stderr): in this process by default, through the same main() the
    console script calls (the 1.2 s of imports a subprocess pays is paid once per test worker), an unexpected
    exception giving returncode 1 and its traceback as a crash would; fresh=True: in a subprocess, a fresh
    interpreter as a user runs it (the NAOqi clients, whose LibQi threads outlive a session, and the console
    entry point itself)."""
    if fresh:
        argv = [sys.executable, "-m", "cpgdraw.scripts.cli", *args]
        return subprocess.run(argv, capture_output=True, text=True, env=ENV, cwd=cwd or os.getcwd(), timeout=timeout)
    with contextlib.chdir(cwd or os.getcwd()):
        return cli(*args)


def in_process(*args) -> tuple[int, str]:
    """The CLI's main() in this process (exit status, stderr): for checks of argument errors, without the
    second of start-up each subprocess costs."""
    from cpgdraw.scripts.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        try:
            code = main(list(args))
        except SystemExit as e:  # argparse's errors
            code = e.code
    return code, err.getvalue()


def cli(*args) -> SimpleNamespace:
    """`cpgdraw ARGS` run in this process, as `cpgdraw` would give it (returncode, stdout, stderr)."""
    from cpgdraw.scripts.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(args))
        except SystemExit as e:  # argparse's errors
            code = e.code
        except Exception:  # a crash: what the interpreter would print, and its exit status
            traceback.print_exc()
            code = 1
    return SimpleNamespace(returncode=code, stdout=out.getvalue(), stderr=err.getvalue())


@contextlib.contextmanager
def served_command(tmp_path, command: str, *options):
    """`cpgdraw COMMAND --port 0 --url-file F OPTIONS` (a server) in a subprocess; yields the URL it wrote once
    serving (its output if it died first), stops it afterwards."""
    url_file = tmp_path / f"{command}.url"
    server = subprocess.Popen(
        [sys.executable, "-m", "cpgdraw.scripts.cli", command, "--port", "0", "--url-file", str(url_file), *options],
        env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    try:
        for _ in range(300):
            if url_file.exists() or server.poll() is not None:
                break
            time.sleep(0.1)
        assert url_file.exists(), server.stdout.read() if server.poll() is not None else f"{command}: no URL after 30 s"
        yield url_file.read_text().strip()
    finally:
        server.terminate()
        server.wait(timeout=15)


def served_cli(tmp_path, *options):
    """`cpgdraw serve-naoqi` in a subprocess on a free port; yields its URL, stops it afterwards."""
    return served_command(tmp_path, "serve-naoqi", *options)


def benchmark(name: str) -> ModuleType:
    """benchmarks/NAME.py as a module: benchmarks are scripts, not a package, so a test loads one from its path."""
    module_name = f"benchmarks_{name}"
    if module_name in sys.modules:
        return sys.modules[module_name]
    spec = importlib.util.spec_from_file_location(module_name, BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module  # dataclasses look their module up while the module runs
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[module_name]
        raise
    return module
