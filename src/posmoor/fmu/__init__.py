"""posmoor.fmu: a scenario's rig, mooring and environment as an FMI 2.0 co-simulation FMU
(pythonfmu; docs/hil-and-fmu.md). Importing the FMU needs posmoor in the importer's Python."""
