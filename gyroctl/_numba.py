"""Compilation conventions shared by the laws and the fast engine.

Every controller law, built-in or a user's, has one signature, :data:`LAW_SIGNATURE`::

    law(t, xc, y, r, p, dxc, u, out) -> None

with ``t`` the dimensionless time, ``xc`` the controller state, ``y`` the measured
plant state ``[q0, q1, dq0, dq1]``, ``r`` the reference ``[qd0, qd1, dqd0, dqd1,
ddqd0, ddqd1]``, ``p`` the packed parameter vector; the law writes the state
derivative into ``dxc``, the control force into ``u`` (2) and its other outputs into
``out``. All arrays are C-contiguous float64. Writing into given arrays, rather than
returning new ones, keeps a compiled closed loop within a few per cent of a
hand-fused one (allocation doubled the run time in our measurements).

The engine kernels take the law as a first-class function of this signature
(:data:`LAW_TYPE`), so they are compiled once and cached across processes whatever
law they run; numba caches a kernel specialised on a plain dispatcher argument under
a name that changes with every process, and would recompile it every time.

Caching caveat (for developers): numba invalidates a cached function when its own
source file changes, not when a compiled function it calls changes in another file.
After editing a helper (``gyroctl.plant.gyroscope_acceleration``, say) in a working
copy, delete the caches: ``find gyroctl -name '*.nb[ic]' -delete``. An installed
gyroctl is not affected: installing rewrites every file.
"""

from __future__ import annotations

import os

import numba
from numba import types

__all__ = ["LAW_PARAMETERS_DOC", "LAW_SIGNATURE", "LAW_TYPE", "compile_law", "helper", "kernel",
           "law"]

_A1 = types.float64[::1]
LAW_SIGNATURE = types.void(types.float64, _A1, _A1, _A1, _A1, _A1, _A1, _A1)
"""numba signature of a controller law."""
LAW_TYPE = types.FunctionType(LAW_SIGNATURE)
"""numba type of a controller law passed to an engine kernel."""

# numba writes its cache beside the sources; when the package is installed read-only it
# falls back to NUMBA_CACHE_DIR or the user's cache folder by itself.
_CACHE = os.environ.get("GYROCTL_NO_CACHE", "") == ""
# Division by zero follows IEEE 754 (error_model="numpy"): it yields inf or nan, which
# the engine's divergence check reports, instead of raising inside a compiled loop.


LAW_PARAMETERS_DOC = """Parameters
----------
t : float
    Dimensionless time [-].
xc : numpy.ndarray
    Controller state, in the kind's state layout [-].
y : numpy.ndarray
    Measured plant state ``[q0, q1, dq0, dq1]`` [-].
r : numpy.ndarray
    Reference ``[qd0, qd1, dqd0, dqd1, ddqd0, ddqd1]`` [-].
p : numpy.ndarray
    Packed parameters, in the kind's parameter layout.
dxc : numpy.ndarray
    The controller state's derivative, written by the law.
u : numpy.ndarray
    The control force (2) [force units], written by the law.
out : numpy.ndarray
    The law's other outputs (the kind's ``output_names``), written by the law."""
"""The Parameters section every law shares (one signature, :data:`LAW_SIGNATURE`);
:func:`law` appends it to a law's docstring that has none."""


def law(func):
    """Compile a controller law with :data:`LAW_SIGNATURE` (cached, releases the GIL).

    A docstring without a Parameters section gets :data:`LAW_PARAMETERS_DOC`.

    Parameters
    ----------
    func : callable
        A function ``law(t, xc, y, r, p, dxc, u, out)`` in numba's subset of Python.

    Returns
    -------
    numba.core.registry.CPUDispatcher
        Callable from Python with numpy arrays, and from the engine kernels.
    """
    import inspect

    doc = inspect.cleandoc(func.__doc__ or "")
    if "\nParameters\n" not in f"\n{doc}":
        func.__doc__ = f"{doc}\n\n{LAW_PARAMETERS_DOC}\n"
    return numba.njit(LAW_SIGNATURE, cache=_CACHE, nogil=True, error_model="numpy")(func)


def helper(func):
    """Compile a helper of the laws: a plain function of floats and arrays (cached).

    Parameters
    ----------
    func : callable
        A function in numba's subset of Python; its signature is inferred at the first
        call.

    Returns
    -------
    numba.core.registry.CPUDispatcher
    """
    return numba.njit(cache=_CACHE, nogil=True, error_model="numpy")(func)


def kernel(signature):
    """Compile an engine kernel with an explicit signature (cached, releases the GIL).

    Parameters
    ----------
    signature : numba.core.typing.templates.Signature
        The kernel's numba signature (its arguments may include :data:`LAW_TYPE`).

    Returns
    -------
    callable
        A decorator compiling a function to a
        :class:`numba.core.registry.CPUDispatcher`.
    """
    return numba.njit(signature, cache=_CACHE, nogil=True, error_model="numpy")


def compile_law(func):
    """Return ``func`` compiled with :data:`LAW_SIGNATURE`.

    Parameters
    ----------
    func : callable
        A numba dispatcher (``@numba.njit``), or a plain Python function in numba's
        subset, with the law signature.

    Returns
    -------
    numba.core.registry.CPUDispatcher

    Raises
    ------
    TypeError
        If it is neither, or does not compile with the law signature.
    """
    if isinstance(func, numba.core.registry.CPUDispatcher):
        if tuple(LAW_SIGNATURE.args) in [tuple(sig) for sig in func.signatures]:
            return func
        try:
            func.compile(LAW_SIGNATURE)
        except Exception as exc:  # numba raises several error types
            raise TypeError(f"controller law {func.__name__!r} does not compile with the "
                            f"law signature {LAW_SIGNATURE}: {exc}") from exc
        return func
    if callable(func):
        return compile_law(numba.njit(cache=False, nogil=True)(func))
    raise TypeError(f"a controller law must be a function, not {type(func).__name__}")
