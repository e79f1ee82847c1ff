"""Suite files: the schema (:mod:`~harness.suite.schema`), loading with file and line in every
error (:mod:`~harness.suite.load`), the load-time checks of every cell
(:mod:`~harness.suite.checks`) and the expansion into cells (:mod:`~harness.suite.cells`).

The public entry points::

    from harness.suite.cells import expand
    from harness.suite.load import load_suite
    suite, text = load_suite("suites/quick.yaml")
    cells = expand(suite)
"""

from harness.suite.cells import Cell, expand
from harness.suite.load import load_suite, parse_suite
from harness.suite.schema import Suite

__all__ = ["Cell", "Suite", "expand", "load_suite", "parse_suite"]
