"""Deprecated location of the controller-variant comparison: now :mod:`posmoor.studies.compare`.

Running variants of a scenario runs the engine, so it is a study, above control in the
layers (issue 10). Importing this module warns; it will be removed in the release after next.
"""

import warnings

from posmoor.studies.compare import (  # noqa: F401  (names of the old module)
    HYBRID_METRICS,
    METRICS,
    BlocksFactory,
    comparison_table,
    default_blocks_factory,
    markdown_table,
    parse_variant,
    run_variants,
    table_metrics,
    variant_metrics,
    write_comparison,
)

warnings.warn(
    "posmoor.control.compare moved to posmoor.studies.compare; the old name goes in the "
    "release after next",
    DeprecationWarning,
    stacklevel=2,
)
