"""idprtl: plans over Gaussian beliefs for PRTL tasks (temporal logic over chance constraints).

    import idprtl
    problem = idprtl.load_spec("specs/examples/reach_avoid.yaml")
    result = idprtl.solve(problem, seed=0)
    if result.plan is not None:
        print(result.plan.inputs.shape, idprtl.verify(problem, result.plan))
        idprtl.plot(problem, result.plan)

The C++ core is the extension ``idprtl._idprtl``; the functions here (idprtl/api.py) check
their arguments and call it. ``idprtl.plot`` needs matplotlib (imported when drawing) and
``python3 -m idprtl.sweep`` needs Dask distributed (both imported only when used).
See docs/python.md.
"""
from ._idprtl import Plan, Problem, Result, SpecError, __version__
from .api import (load_plan, load_plan_string, load_spec, load_spec_string, simulate, solve,
                  tune_process_allocator, verify)

__all__ = ['Plan', 'Problem', 'Result', 'SpecError', 'load_plan', 'load_plan_string', 'load_spec',
           'load_spec_string', 'plot', 'simulate', 'solve', 'tune_process_allocator', 'verify',
           '__version__']

# The function idprtl.plot (its module, idprtl/plot.py, imports matplotlib only when drawing).
from .plot import plot  # noqa: E402
