"""The test suite.  Imported before every test module, so Hypothesis is set up here once.

Property tests must try the same examples whichever tests ran before them and whichever machine
runs them, so that their time is bounded and a failure repeats:

* profile ``multistring_sim`` (the default): ``derandomize=True`` (examples from a fixed seed per
  test), ``database=None`` (no examples carried over from earlier runs in ``.hypothesis/``);
* Hypothesis (>= 6.131) also mixes in constants it mines from every *local* module in
  ``sys.modules`` (this project's, installed editable, and the test modules), so the examples
  changed with the modules a run had imported so far: there is no setting for it, so its hook
  is replaced by one that finds none (``tests/test_lint.py`` fails if the hook disappears).

``MULTISTRING_SIM_HYPOTHESIS_PROFILE=explore`` runs random, new examples instead (to look for
bugs; a failure prints its reproduction blob).
"""

from __future__ import annotations

import os

try:
    from hypothesis import Phase, settings
    from hypothesis.internal.conjecture import providers as _providers
except ImportError:  # pragma: no cover - Hypothesis is a test extra
    pass
else:
    # (no explain phase: on a failure it reruns the shrunk example under a line tracer, which takes
    # minutes per example of a simulation and more than an hour for a test of several -- seen on
    # Python 3.12; the failure and its reproduction blob are reported without it)
    _phases = [p for p in Phase if p is not Phase.explain]
    settings.register_profile('multistring_sim', derandomize=True, database=None, print_blob=True, phases=_phases)
    settings.register_profile('explore', derandomize=False, database=None, print_blob=True, phases=_phases)
    settings.load_profile(os.environ.get('MULTISTRING_SIM_HYPOTHESIS_PROFILE', 'multistring_sim'))

    if hasattr(_providers, '_get_local_constants') and hasattr(_providers, 'Constants'):
        _EMPTY_CONSTANTS = _providers.Constants()

        def _no_local_constants() -> object:
            return _EMPTY_CONSTANTS

        _providers._get_local_constants = _no_local_constants
