"""Study-level helpers: they run whole scenarios through the engine (the top layer, with the CLI).

:mod:`posmoor.studies.compare` runs controller variants of one scenario and tabulates them
(thesis Table 4.4); :mod:`~posmoor.studies.runs` and :mod:`~posmoor.studies.closed_loop` hold
measures any study may use. Each study's own runs, tables and figures are here too
(``closed_loop_runs``/``closed_loop_tables``, ``reliability``/``reliability_report``); the
studies themselves are Jupytext notebooks in the repository's ``studies/`` folder, rendered
into their pages in ``docs/`` by :mod:`posmoor.studies.notebook`
(``python -m posmoor.studies render studies/NAME.md -o docs/NAME.md``).
"""
