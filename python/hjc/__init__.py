"""hjc: timed STL specs -> Hamilton-Jacobi reachability value functions.

The Python face of the hjc C++ library (python/README.md):

    import hjc
    sol = hjc.compile("specs/drone.stl")          # a Solution (output="drone.h5" writes the file too)
    sol.value([[3.0, 3.0], [0.0, 0.0]])            # V at the rows of an (n, d) array
    V = sol.values()                               # V(., 0) on the grid: a read-only view, no copy
    hjc.plan(hjc.check("specs/drone.stl"))         # the GRA stages it is computed with
    run = hjc.simulate(sol, [3.0, 3.0])            # the closed loop (hjc simulate): run.t, run.x, run.events
    hjc.monitor(sol, run)                          # the spec's robustness on a trace (hjc monitor)
    hjc.certify(sol, samples=100, margin=0.1)      # V's sign against random closed loops (hjc certify)

Everything here is the compiled module hjc._hjc; this file only re-exports it.
"""

# The module's arrays are numpy's; without numpy the extension would import
# and then fail at its first array with a message that does not say why.
try:
    import numpy  # noqa: F401
except ImportError as _e:  # pragma: no cover - tested in a subprocess
    raise ImportError(
        "hjc needs numpy, which cannot be imported here "
        f"({_e}); install it (Debian: apt install python3-numpy; pip: pip install numpy)"
    ) from _e
del numpy

from ._hjc import (  # noqa: E402,F401  (the package's API)
    Cancelled,
    Certificate,
    Diagnostic,
    DiagnosticError,
    Model,
    OutsideGrid,
    Plan,
    PlanController,
    Progress,
    Simulation,
    Solution,
    SolveError,
    SpecFile,
    SpecWarning,
    TraceError,
    ValueFileError,
    __commit__,
    __version__,
    certify,
    check,
    compile,
    load,
    monitor,
    parse,
    plan,
    simulate,
)

__all__ = [
    "Cancelled", "Certificate", "Diagnostic", "DiagnosticError", "Model", "OutsideGrid", "Plan", "PlanController",
    "Progress", "Simulation", "Solution", "SolveError", "SpecFile", "SpecWarning", "TraceError", "ValueFileError",
    "certify", "check", "compile", "load", "monitor", "parse", "plan", "simulate",
]
