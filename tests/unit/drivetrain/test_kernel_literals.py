"""No kernel calls another with a Python literal argument unless it is meant to.

numba compiles a jitted function once per distinct tuple of argument types, and a Python
int or bool passed from jitted code - ``f(x, 0, False)``, or a variable that holds such a
constant for part of numba's type inference (``n = 0`` before ``n += 1``) - is a type of
its own (``Literal[int](0)``). Each such call compiled its callee, and everything the
callee calls, again: the engine kernel had seven copies of ``_jl_rk4`` and four of
``_jl_ev``, and a cold ``launch-mc -n 100`` on the 2-core machine compiled for about
145 s, 82 s once its calls passed numpy scalars (``_ZERO``, ``_ONE``, ``_NO`` ... of
:mod:`judderlab.drivetrain._kernel`; BENCHMARKS.md, "tenth part").

This reads the kernels' sources (no compile): every call of a kernel function (a name
starting ``_jl``, or a jitted function of the same module) given an int or bool literal, a module-level int constant, or a local
name whose first assignment is one, is reported, unless it is one of the specialisations below, which are
deliberate (the literal selects what the callee compiles to; each gives a few copies of a
small function or of one whose modes differ).
"""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[3] / "src" / "judderlab"

#: (module, callee, argument index): literal on purpose
DELIBERATE = {
    # the normal-force table read left- or right-sided (two copies of a small function)
    ("bench/_fused_events.py", "_jlb_force", 3), ("bench/_fused_kernel.py", "_jlb_force", 3),
    # the bench and growth modes of the fused chunk: each mode compiles to its own loop
    *{("bench/_fused_kernel.py", "_jlb_chunk", i) for i in (15, 16, 17, 18, 27, 28, 29)},
    # the damping fits' parameter count (3 or 5): unrolled per count
    ("bench/_fitkernel.py", "_jl_pass", 9), ("bench/_fitkernel.py", "_jl_solve_small", 2),
}
MODULES = ["drivetrain/_kernel.py", "bench/_fused_kernel.py", "bench/_fused_events.py", "bench/_fused_steps.py",
           "bench/_fused_force.py", "bench/_fused_growth.py", "bench/_fitkernel.py", "vehicle/_rating_kernel.py",
           "programme/_plan_kernel.py", "drivetrain/_tilecopy.py", "friction/registry.py"]


def _is_literal(node) -> bool:
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        node = node.operand
    return isinstance(node, ast.Constant) and isinstance(node.value, (bool, int))


def _names(targets, values):
    for t, v in zip(targets, values):
        if isinstance(t, ast.Tuple) and isinstance(v, ast.Tuple):
            yield from _names(t.elts, v.elts)
        elif isinstance(t, ast.Name):
            yield t.id, v


def parameters(text: str) -> dict[str, list[str]]:
    """The parameter names of every function defined in ``text``."""
    return {fn.name: [a.arg for a in fn.args.args] for fn in ast.walk(ast.parse(text))
            if isinstance(fn, ast.FunctionDef)}


def literal_calls(text: str, params: dict | None = None, ints=()) -> list[tuple[str, int | str, str, str]]:
    """(caller, callee, argument index or keyword, argument text) of every kernel call in
    ``text`` given a literal (see the module docstring; ``ints``: more names that hold a
    Python int or bool, the module's globals at run time), but a whole-batch call's first
    member: a
    literal 0 for a parameter named ``b0`` (of the callee in ``text`` or in ``params``).
    That one is deliberate: with the members' loop known to start at 0 the engine kernel's
    whole-batch RK4 step ran about 25 % faster (C180, 2,048 members, 480-540 against 680-700
    ns per member-step), for one more copy of each function next to the single-member one."""
    tree = ast.parse(text)
    params = {**(params or {}), **parameters(text)}
    constants = {name for node in tree.body if isinstance(node, ast.Assign)
                 for name, value in _names([node.targets[0]], [node.value]) if _is_literal(value)}
    jitted = {fn.name for fn in ast.walk(tree) if isinstance(fn, ast.FunctionDef)
              and any("jit" in ast.unparse(d) for d in fn.decorator_list)}
    found = []
    for fn in ast.walk(tree):
        if not isinstance(fn, ast.FunctionDef):
            continue
        first = {}  # a local's first assignment in the text: its type when inference starts
        for node in sorted((n for n in ast.walk(fn) if isinstance(n, ast.Assign)), key=lambda n: n.lineno):
            for t in node.targets:
                for name, value in _names([t], [node.value]):
                    first.setdefault(name, value)
        held = constants | set(ints) | {name for name, value in first.items() if _is_literal(value)}

        def literal(a):
            if isinstance(a, ast.IfExp):
                return literal(a.body) or literal(a.orelse)
            return _is_literal(a) or (isinstance(a, ast.Name) and a.id in held)

        for node in ast.walk(fn):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and (
                    node.func.id.startswith("_jl") or node.func.id in jitted):
                names = params.get(node.func.id, [])
                found += [(fn.name, node.func.id, i, ast.unparse(a)) for i, a in enumerate(node.args) if literal(a)
                          and not (i < len(names) and names[i] == "b0" and ast.unparse(a) == "0")]
                found += [(fn.name, node.func.id, k.arg, ast.unparse(k.value)) for k in node.keywords
                          if literal(k.value) and not (k.arg == "b0" and ast.unparse(k.value) == "0")]
    return found


def test_the_lint_finds_literal_arguments():
    """The check itself: a literal, a negative literal, a constant of the module, a local
    first set from a literal and a conditional of literals are found; numpy scalars,
    floats, expressions and a whole-batch call's first member (b0 = 0) are not."""
    text = inspect.cleandoc("""
        _K = 3
        @njit
        def h(x, k, b0):
            return x
        def g(x):
            return h(x, 0, 0)
        _Z = np.int64(0)
        def f(a, n):
            m = 0
            for i in range(n):
                m += 1
            _jl_g(a, 0, -1, True, _K, m, 1 if n else 2, flag=False)
            _jl_g(a, _Z, 0.0, n + 1, np.bool_(False), a[0], _R, flag=_Z)
    """)
    found = [(c, i) for _, c, i, _ in literal_calls(text, ints={"_R"})]
    assert found == [("h", 1)] + [("_jl_g", k) for k in range(1, 7)] + [("_jl_g", "flag"), ("_jl_g", 6)]


def _python_ints(mod) -> set[str]:
    """The names of a module's globals that hold a Python int or bool (numba types those as
    literals; a numpy scalar it does not)."""
    return {name for name, value in vars(mod).items() if type(value) in (int, bool)}


@pytest.mark.parametrize("module", MODULES)
def test_kernels_pass_no_literal_by_accident(module):
    import importlib

    mod = importlib.import_module("judderlab." + module.removesuffix(".py").replace("/", "."))
    found = [f"{caller} -> {callee}, argument {i}: {arg}" for caller, callee, i, arg in
             literal_calls((SRC / module).read_text(encoding="utf-8"), ints=_python_ints(mod))
             if (module, callee, i) not in DELIBERATE]
    assert not found, f"{module}: kernel calls with a literal argument (pass a numpy scalar): {found}"


@pytest.mark.parametrize("case", ["c180", "bench", "three_clutches", "opening_clutch"])
def test_generated_kernels_pass_no_literal(case):
    """The kernels generated per topology: the template's calls and the generated ones."""
    from judderlab.drivetrain import _topology
    from judderlab.drivetrain._kernel import for_registered_laws

    from .test_generated_kernel import _topo

    kernel = parameters((SRC / "drivetrain" / "_kernel.py").read_text(encoding="utf-8"))
    kmod = for_registered_laws()
    found = literal_calls(_topology.generated_source(_topo(case), kmod), kernel, ints=_python_ints(kmod))
    assert not found, f"generated kernel of {case}: kernel calls with a literal argument: {found}"
