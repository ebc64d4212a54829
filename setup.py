"""The build step of ``pip install``: vislight's kernels compiled ahead of time.

Everything else is declared in ``pyproject.toml``. This adds two extension modules,
``vislight.rays._aot`` and ``vislight.rays._aot_tracer`` (:data:`vislight.rays.aot.MODULES`):
the serial numba kernels listed in :data:`vislight.rays.aot.EXPORTS`, compiled by
``numba.pycc`` (for a generic x86-64 CPU, so that a wheel runs anywhere) with their GIL
released, and the digest of their source files (``stamp()``). The two are compiled at
once, each in its own process (``python setup.py --vislight-kernels MODULE TARGET``):
numba compiles on one core, and the ray tracer's passes are about half of the work.
Where they cannot be built (no C compiler), the install goes on with a warning and the
kernels are compiled by numba on first use, as without this step;
``VISLIGHT_REQUIRE_AOT=1`` makes that an error instead (CI), ``VISLIGHT_SKIP_AOT=1``
skips the step. Extensions already built from the same sources, setup.py, numba and
Python (their keys in ``__pycache__``) are kept: a second install compiles nothing.
"""

from __future__ import annotations

import importlib
import os
import shutil
import sys
import time
import types

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))


def _import_bare(module: str):
    """``module``, its packages not yet imported set up without their ``__init__`` (the
    tracer's package imports PyVista, which the build does not have)."""
    parts = module.split(".")
    for k in range(2, len(parts)):
        name = ".".join(parts[:k])
        if name not in sys.modules:
            package = types.ModuleType(name)
            package.__path__ = [os.path.join(HERE, *parts[:k])]
            sys.modules[name] = package
    return importlib.import_module(module)


def compile_kernels(target: str, module: str) -> float:
    """Compile the exports of :data:`vislight.rays.aot.EXPORTS` that ``module`` (one of
    :data:`vislight.rays.aot.MODULES`) holds into the extension file ``target``; returns
    the seconds it took."""
    t0 = time.perf_counter()
    sys.path.insert(0, HERE)  # the vislight being built, not an installed one
    import numba.pycc.compiler as pycc_compiler
    from numba.pycc import CC

    class _Flags(pycc_compiler.Flags):
        """The exported functions' wrappers release the GIL (``nogil=True``)."""

        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.release_gil = True

    pycc_compiler.Flags = _Flags
    models: dict = {}  # each export's error model: its numba dispatcher's (as it compiles)
    compile_extra = pycc_compiler.compile_extra

    def _compile_extra(typingctx, targetctx, func, args, ret, flags, *rest, **kw):
        flags = flags.copy()
        flags.error_model = models.get(func, "python")
        return compile_extra(typingctx, targetctx, func, args, ret, flags, *rest, **kw)

    pycc_compiler.compile_extra = _compile_extra
    from vislight.rays import aot

    cc = CC(module)
    cc.output_dir = os.path.dirname(target)
    cc.output_file = os.path.basename(target)
    for name, (source, function, args, ret) in aot.EXPORTS.items():
        if aot.module_of(name) != module:
            continue
        fn = getattr(_import_bare(source), function)
        py = getattr(fn, "py_func", fn)  # a numba dispatcher, or a plain function
        if py is fn:  # a plain function: numpy's (inf and NaN, no exception)
            models[py] = "numpy"
        else:  # numba's own default is "python"
            models[py] = fn.targetoptions.get("error_model", "python")
        cc.export(name, f"{ret}({', '.join(args)})")(py)
    a, b, c, d = aot.source_digest()
    space: dict = {}
    exec(f"def stamp():\n    return ({a}, {b}, {c}, {d})\n", space)  # the digest, as code
    cc.export("stamp", "UniTuple(i8, 4)()")(space["stamp"])
    os.makedirs(cc.output_dir, exist_ok=True)
    cc.compile()
    return time.perf_counter() - t0


def build_key() -> str:
    """What the extension is built from: the digest of the kernels' sources, this file,
    numba's and Python's versions and the machine. An extension already built with the
    same key is kept (a second ``pip install -e .`` of the same tree compiles nothing)."""
    import hashlib
    import platform

    import numba

    sys.path.insert(0, HERE)  # the vislight being built, not an installed one
    from vislight.rays import aot

    digest = hashlib.sha256(repr(aot.source_digest()).encode())
    with open(os.path.join(HERE, "setup.py"), "rb") as fh:
        digest.update(fh.read())
    digest.update(f"{numba.__version__} {sys.version} {platform.machine()}".encode())
    return digest.hexdigest()


def _compile_at_once(targets: dict[str, str]) -> float:
    """Compile each of ``targets`` (a module of :data:`vislight.rays.aot.MODULES` to its
    extension file) in its own process, all at once; returns the seconds it took."""
    import subprocess

    t0 = time.perf_counter()
    procs = {
        module: subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), "--vislight-kernels", module, target],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for module, target in targets.items()
    }
    failed = []
    for module, proc in procs.items():
        out, _ = proc.communicate()
        if proc.returncode != 0:
            failed.append(f"{module}: exit status {proc.returncode}: {out[-2000:]}")
    if failed:
        raise RuntimeError("; ".join(failed))
    return time.perf_counter() - t0


class BuildKernels(build_ext):
    """``build_ext`` that compiles :data:`vislight.rays.aot.EXPORTS` with numba.pycc (the
    first of the kernels' extensions to be built builds them all, at once)."""

    def build_extension(self, ext: Extension) -> None:
        if ext.name not in KERNEL_EXTENSIONS:
            super().build_extension(ext)
            return
        if os.environ.get("VISLIGHT_SKIP_AOT") or getattr(self, "_kernels_built", False):
            return
        self._kernels_built = True
        key = ""
        try:
            key = build_key()
        except Exception:  # no numba here: compile_kernels reports it
            pass
        editable = bool(self.inplace or getattr(self, "editable_mode", False))
        todo: dict[str, str] = {}
        stamps: list[str] = []
        for name in KERNEL_EXTENSIONS:
            target = os.path.abspath(self.get_ext_fullpath(name))
            # an editable install copies the extension into the source tree: kept there,
            # with its key, an unchanged one is copied back instead of compiled again
            here = os.path.join(HERE, *name.split(".")[:-1])
            kept = os.path.join(here, os.path.basename(target))
            stamp = os.path.join(here, "__pycache__", os.path.basename(target) + ".key")
            stamps.append(stamp)
            try:
                with open(stamp) as fh:
                    if key and os.path.exists(kept) and fh.read() == key:
                        if kept != target:
                            os.makedirs(os.path.dirname(target), exist_ok=True)
                            shutil.copyfile(kept, target)
                        continue
            except OSError:  # no key yet
                pass
            os.makedirs(os.path.dirname(target), exist_ok=True)
            todo[name.rsplit(".", 1)[1]] = target
        if not todo:
            print("vislight: kernels compiled ahead of time: kept (unchanged)", file=sys.stderr)
            return
        try:
            seconds = _compile_at_once(todo)
        except Exception as exc:  # no compiler, no numba: numba compiles on first use
            if os.environ.get("VISLIGHT_REQUIRE_AOT"):  # not swallowed as an optional's error
                raise RuntimeError(
                    f"VISLIGHT_REQUIRE_AOT=1: kernels not compiled ({exc!r})"
                ) from exc
            print(f"vislight: kernels not compiled ahead of time ({exc!r}); numba will "
                  "compile them on first use", file=sys.stderr)  # fmt: skip
            return
        print(f"vislight: kernels compiled ahead of time in {seconds:.1f} s "
              f"({len(todo)} modules at once)", file=sys.stderr)  # fmt: skip
        if key and editable:
            for stamp in stamps:
                os.makedirs(os.path.dirname(stamp), exist_ok=True)
                with open(stamp, "w") as fh:
                    fh.write(key)


#: The kernels' extension modules (:data:`vislight.rays.aot.MODULES`, named here: the
#: build cannot import vislight before its dependencies are there).
KERNEL_EXTENSIONS = ("vislight.rays._aot", "vislight.rays._aot_tracer")

if __name__ == "__main__" and sys.argv[1:2] == ["--vislight-kernels"]:  # one module's build
    compile_kernels(sys.argv[3], sys.argv[2])
    sys.exit(0)

setup(
    # optional: an extension this step could not compile (no compiler, no numba) is left
    # out of what an editable install copies, not an error (numba compiles on first use)
    ext_modules=[Extension(name, sources=[], optional=True) for name in KERNEL_EXTENSIONS],
    cmdclass={"build_ext": BuildKernels},
)
