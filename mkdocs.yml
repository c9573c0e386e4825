# Documentation site: `mkdocs build --strict` (Debian's mkdocs package; ctest label docs).
site_name: rbcflow
site_description: Red blood cells in capillaries (SPH + spring-network membrane)
docs_dir: docs
site_dir: build/site
theme:
  name: readthedocs
  navigation_depth: 3
use_directory_urls: false
strict: true
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - attr_list
nav:
  - Home: index.md
  - Guide:
      - Installing and the quick start: guide/installing.md
      - shapegen: guide/shapegen.md
      - flowsolver: guide/flowsolver.md
      - stretch: guide/stretch.md
      - Configuration reference: guide/config-reference.md
      - Outputs and ParaView: guide/outputs-and-paraview.md
      - Pipelines, make -j, Slurm, resuming: guide/pipelines.md
      - Exit codes and guarantees: guide/exit-codes-and-guarantees.md
  - Model:
      - The membrane: model/membrane.md
      - WLC-POW springs and membrane viscosity: model/wlc-pow.md
      - SPH: model/sph.md
      - Cells, coupling and contact: model/cells-and-contact.md
      - Time stepping: model/time-stepping.md
  - Validation: validation/index.md
  - Studies:
      - Overview: studies/index.md
      - S0 rest shape: studies/s0.md
      - S1 shear flow: studies/s1.md
      - S2 stenosed capillary: studies/s2.md
      - S3 initial position: studies/s3.md
      - S4 bending stiffness: studies/s4.md
      - S5 narrow capillary: studies/s5.md
      - S6 critical diameter: studies/s6.md
      - S7 stretching: studies/s7.md
      - Committed summaries:
          - S3 quick: studies/results/s3/quick/s3.md
          - S3 paper: studies/results/s3/paper/s3.md
          - S4 quick: studies/results/s4/quick/s4.md
          - S5 quick: studies/results/s5/quick/s5.md
          - S6 quick: studies/results/s6/quick/critical_diameter.md
          - S7 quick: studies/results/s7/quick/s7.md
          - S7 paper: studies/results/s7/paper/s7.md
  - Replicability: replicability.md
  - Performance: performance.md
  - Known limitations: known-limitations.md
  - Development: development.md
