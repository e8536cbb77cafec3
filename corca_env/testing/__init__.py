"""Test oracles shipped with the package (as PettingZoo ships ``pettingzoo.test``).

:mod:`corca_env.testing.rvo2` builds random ORCA scenes and asks the real RVO2 library (through
``pyrvo``, the ``test`` extra) for its answer, so any ORCA implementation can be checked against it.
"""
