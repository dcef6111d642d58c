"""The paper's method, pure: spline, contacts, cost, optimiser, insertion, correction and the
correction loop. It imports neither the wire protocol nor Zenoh nor the service
(``touchpath.planner``); the import contracts in pyproject.toml hold it to that.

Nothing is imported here, so ``import touchpath.method.x`` loads only what ``x`` needs.
"""
