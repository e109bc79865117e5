"""hjc: timed STL specs -> Hamilton-Jacobi reachability value functions.

The Python face of the hjc C++ library (python/README.md):

    import hjc
    sol = hjc.compile("specs/drone.stl")          # a Solution (output="drone.h5" writes the file too)
    sol.value([[3.0, 3.0], [0.0, 0.0]])            # V at the rows of an (n, d) array
    V = sol.values()                               # V(., 0) on the grid: a read-only view, no copy
    hjc.plan(hjc.check("specs/drone.stl"))         # the GRA stages it is computed with

Everything here is the compiled module hjc._hjc; this file only re-exports it.
"""

from ._hjc import (  # noqa: F401  (the package's API)
    Cancelled,
    Diagnostic,
    DiagnosticError,
    Model,
    OutsideGrid,
    Plan,
    Progress,
    Solution,
    SolveError,
    SpecFile,
    SpecWarning,
    ValueFileError,
    __commit__,
    __version__,
    check,
    compile,
    load,
    parse,
    plan,
)

__all__ = [
    "Cancelled", "Diagnostic", "DiagnosticError", "Model", "OutsideGrid", "Plan", "Progress", "Solution",
    "SolveError", "SpecFile", "SpecWarning", "ValueFileError", "check", "compile", "load", "parse", "plan",
]
