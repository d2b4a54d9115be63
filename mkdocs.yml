# posmoor documentation site: `make docs` builds it into site/ (MkDocs + mkdocstrings).
site_name: posmoor
site_description: Simulation, design and control of thruster-assisted position mooring
docs_dir: docs
site_dir: site
strict: true
# generated tables of the studies, linked from their pages
not_in_nav: |
  /figures/**
theme:
  name: material
  features: [navigation.sections, content.code.copy]
nav:
  - Home: index.md
  - "Tutorial: your own rig and mooring": tutorial-own-rig.md
  - Results and extremes: results.md
  - Studies:
      - CyberRig I hydrodynamic database: hydro-cyberrig1.md
      - Closed-loop study (thesis Table 4.4 redone): closed-loop-study.md
      - Reliability study (storm and line break): reliability-study.md
      - Wave-frequency fidelity (fluid memory, QTFs, RAOs, tank): hydro-fidelity.md
      - Supervision, fault detection and changing weather: supervision.md
      - FDI study (thrusters, references, gyros): fdi-refs-study.md
      - Hybrid study (fuel, forced positioning, the storm): hybrid-study.md
      - Line-break study (detection without load cells, recovery): line-break-study.md
      - Operability over North Sea weather: operability-study.md
      - Design check of the north-sea spread (DNV-OS-E301): design-check-north-sea.md
  - Design verification: design.md
  - Live operator console: console.md
  - Hardware in the loop and FMU co-simulation: hil-and-fmu.md
  - Reference:
      - Architecture (blocks, signals, data path): architecture.md
      - Conventions: conventions.md
      - References: references.md
      - Input validation and limits: input-validation.md
  - API reference:
      - Simulation: api/simulation.md
      - Mooring: api/mooring.md
      - Analysis: api/analysis.md
      - Scenario: api/scenario.md
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
