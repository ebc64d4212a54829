"""The build step of ``pip install``: vislight's kernels compiled ahead of time.

Everything else is declared in ``pyproject.toml``. This adds one extension module,
``vislight.rays._aot``: the serial numba kernels listed in
:data:`vislight.rays.aot.EXPORTS`, compiled by ``numba.pycc`` (for a generic x86-64 CPU,
so that a wheel runs anywhere) with their GIL released, and the digest of their source
files (``stamp()``). Where it cannot be built (no C compiler), the install goes on with a
warning and the kernels are compiled by numba on first use, as without this step;
``VISLIGHT_REQUIRE_AOT=1`` makes that an error instead (CI), ``VISLIGHT_SKIP_AOT=1``
skips the step.
"""

from __future__ import annotations

import importlib
import os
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


def compile_kernels(target: str) -> float:
    """Compile :data:`vislight.rays.aot.EXPORTS` into the extension file ``target``;
    returns the seconds it took."""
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

    cc = CC("_aot")
    cc.output_dir = os.path.dirname(target)
    cc.output_file = os.path.basename(target)
    for name, (module, function, args, ret) in aot.EXPORTS.items():
        fn = getattr(_import_bare(module), function)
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


class BuildKernels(build_ext):
    """``build_ext`` that compiles :data:`vislight.rays.aot.EXPORTS` with numba.pycc."""

    def build_extension(self, ext: Extension) -> None:
        if ext.name != "vislight.rays._aot":
            super().build_extension(ext)
            return
        if os.environ.get("VISLIGHT_SKIP_AOT"):
            return
        target = self.get_ext_fullpath(ext.name)
        try:
            seconds = compile_kernels(os.path.abspath(target))
        except Exception as exc:  # no compiler, no numba: numba compiles on first use
            if os.environ.get("VISLIGHT_REQUIRE_AOT"):
                raise
            print(f"vislight: kernels not compiled ahead of time ({exc!r}); numba will "
                  "compile them on first use", file=sys.stderr)  # fmt: skip
            return
        print(f"vislight: kernels compiled ahead of time in {seconds:.1f} s", file=sys.stderr)


setup(
    ext_modules=[Extension("vislight.rays._aot", sources=[])],
    cmdclass={"build_ext": BuildKernels},
)
