"""Docstrings stay true to the code: documented parameters, and examples that run.

In the spirit of python-control's own docstring test (control/tests/docstrings_test.py):
every public function, class and method of every gyroctl module has a numpydoc
``Parameters`` section naming exactly the parameters of its signature, and the main
entry points carry an ``Examples`` section whose ``>>>`` lines run and print what they
show.
"""

from __future__ import annotations

import doctest
import importlib
import inspect
import io
import pkgutil

import numba
import numpydoc.docscrape as npd
import pytest

import gyroctl


def _modules():
    """Every module of the gyroctl package except ``gyroctl.__main__``."""
    names = ["gyroctl"] + [m.name for m in pkgutil.walk_packages(gyroctl.__path__, "gyroctl.")]
    return [importlib.import_module(n) for n in sorted(names) if n != "gyroctl.__main__"]


def _plain(obj):
    """The Python function behind a numba dispatcher; anything else unchanged."""
    return obj.py_func if isinstance(obj, numba.core.registry.CPUDispatcher) else obj


def _defined_here(obj, module_name: str) -> bool:
    return getattr(_plain(obj), "__module__", None) == module_name


def _public_objects():
    """``(qualified name, object)`` of every public function, class and method.

    Each object is checked once, in the module that defines it (a re-export is the
    same object). Methods are those a public class defines itself (not inherited),
    including static and class methods; properties take no parameters.
    """
    for module in _modules():
        for name, obj in sorted(vars(module).items()):
            if name.startswith("_") or not _defined_here(obj, module.__name__):
                continue
            func = _plain(obj)
            if inspect.isfunction(func):
                yield f"{module.__name__}.{name}", func
            elif inspect.isclass(obj):
                yield f"{module.__name__}.{name}", obj
                for attr, member in sorted(vars(obj).items()):
                    if attr.startswith("_"):
                        continue
                    if isinstance(member, staticmethod | classmethod):
                        member = member.__func__
                    member = _plain(member)
                    if inspect.isfunction(member):
                        yield f"{module.__name__}.{name}.{attr}", getattr(obj, attr)


def _documented(doc) -> list[str]:
    """The names in a parsed docstring's Parameters section (``x, y : float`` is two)."""
    names = []
    for param in doc["Parameters"]:
        names += [n.strip() for n in param.name.split(",") if n.strip()]
    return names


def _signature_names(obj) -> list[str]:
    """The parameters as a docstring names them: ``*args``, ``**kwargs``; no self/cls."""
    sig = inspect.signature(obj)
    names = []
    for name, par in sig.parameters.items():
        if name in ("self", "cls"):
            continue
        if par.kind is inspect.Parameter.VAR_POSITIONAL:
            name = "*" + name
        elif par.kind is inspect.Parameter.VAR_KEYWORD:
            name = "**" + name
        names.append(name)
    return names


def _parse(obj):
    if inspect.isclass(obj):
        # The class docstring documents the constructor (numpydoc convention).
        return npd.ClassDoc(obj, config={"show_class_members": False})
    return npd.FunctionDoc(_plain(obj))


def _own_constructor(cls) -> bool:
    """Whether gyroctl wrote the class's constructor (its own, a dataclass's, a base's).

    A constructor inherited from outside gyroctl (an exception's, an enum's,
    :class:`control.TimeResponseData`'s) is documented where it is written.
    """
    init = inspect.unwrap(cls.__init__)
    return getattr(init, "__module__", "").split(".")[0] == "gyroctl"


def _mismatch(obj) -> str | None:
    """What is wrong with the Parameters section of ``obj``'s docstring, or None."""
    if inspect.isclass(obj) and not _own_constructor(obj):
        return None
    expected = _signature_names(obj)
    documented = _documented(_parse(obj))
    missing = [n for n in expected if n not in documented]
    extra = [n for n in documented if n not in expected]
    twice = sorted({n for n in documented if documented.count(n) > 1})
    if not (missing or extra or twice):
        return None
    return "; ".join(f"{what}: {', '.join(names)}" for what, names in
                     (("undocumented", missing), ("not a parameter", extra),
                      ("documented twice", twice)) if names)


def test_every_public_callable_documents_exactly_its_parameters():
    objects = dict(_public_objects())
    # The walk reaches the whole package: the registry, a numba law, a spec record,
    # the front ends (a broken walk would check nothing and pass).
    for name in ("gyroctl.laws.registry.get", "gyroctl.laws.bpidgsmc.bpidgsmc_law",
                 "gyroctl.laws.design.ControllerDesign", "gyroctl.app.cli.main",
                 "gyroctl.plant.gyroscope_statespace"):
        assert name in objects
    wrong = {name: why for name, obj in objects.items() if (why := _mismatch(obj))}
    assert wrong == {}


def test_a_wrong_parameters_section_is_flagged():
    # The checker itself. Expected, from f below: c and **kwargs are in the signature
    # and not in the section, d is in the section and not in the signature, b is
    # documented twice; a and *args are right.
    def f(a, b, *args, c=1, **kwargs):
        """Summary.

        Parameters
        ----------
        a, b : float
            Two.
        b : float
            Again.
        d : int
            Not a parameter.
        *args
            Positional.
        """

    assert _mismatch(f) == ("undocumented: c, **kwargs; not a parameter: d; "
                            "documented twice: b")


# -- Examples that run ------------------------------------------------------------------

# The main entry points, by module: each has an Examples section. Every example in
# these modules runs (frequency_grid's too), with the flags below.
ENTRY_POINTS = {
    "gyroctl.plant": ("gyroscope_statespace", "modal_analysis"),
    "gyroctl.systems": ("closed_loop",),
    "gyroctl.batch": ("simulate_batch",),
    "gyroctl.config": ("load_config",),
    "gyroctl.simulation": ("simulate",),
    "gyroctl.analysis.linearisation": ("linear_loop",),
    "gyroctl.laws.design": ("ControllerDesign",),
}
FLAGS = doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS


def _run(tests) -> tuple[int, str]:
    """Run doctests; return the number of failures and the runner's report."""
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    report = io.StringIO()
    for test in tests:
        runner.run(test, out=report.write)
    return runner.failures, report.getvalue()


@pytest.mark.parametrize("module_name", sorted(ENTRY_POINTS))
def test_examples_run(module_name):
    module = importlib.import_module(module_name)
    tests = [t for t in doctest.DocTestFinder().find(module) if t.examples]
    found = {t.name.removeprefix(module_name + ".") for t in tests}
    assert set(ENTRY_POINTS[module_name]) <= found  # each entry point has examples
    failures, report = _run(tests)
    assert failures == 0, report


def test_a_wrong_example_fails():
    # The runner itself: an example whose shown output is not what it prints.
    def f():
        """Summary.

        >>> 1 + 1
        3
        """

    failures, report = _run(doctest.DocTestFinder().find(f, "f", globs={}))
    assert failures == 1 and "Expected:\n    3\nGot:\n    2" in report
