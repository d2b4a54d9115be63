"""Study-level helpers: they run whole scenarios through the engine (the top layer, with the CLI).

:mod:`posmoor.studies.compare` runs controller variants of one scenario and tabulates them
(thesis Table 4.4). The study scripts themselves live in the repository's ``studies/`` folder
and render their pages into ``docs/``.
"""
