site_name: rotcyl
site_description: Dynamics of the compressed-air engine with rotating cylinders (Tusi-couple crank)
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks/
validation:
  nav:
    omitted_files: info
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo

hooks:
  - docs/hooks/rotcyl_pages.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details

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
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            show_if_no_docstring: false
            merge_init_into_class: true
            heading_level: 4

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - How do I…: how-do-i.md
  - Gallery: gallery/index.md
  - Using rotcyl:
      - The command line: cli.md
      - Configuration: configuration.md
      - Outputs: outputs.md
      - Columns and metrics: columns.md
      - The app and animations: app.md
  - Physics:
      - Conventions: conventions.md
      - The models: models.md
      - The air drive and path: air-drive.md
      - Real-gas air: real-gas.md
  - Studies:
      - The paper case: studies/paper.md
      - Rigid against multibody: studies/compare.md
      - Modes and critical speeds: studies/modes.md
      - Operating map: studies/map.md
      - Flywheel: studies/flywheel.md
      - Tank run: studies/tank.md
      - Starting torque: studies/starting-torque.md
      - Sweep, sensitivity, optimize: studies/design.md
      - Slider-crank side by side: studies/slider-crank.md
      - Balancing: studies/balance.md
      - Friction losses: studies/losses.md
      - Measured indicator data: studies/pv-compare.md
      - Identification: identify.md
      - Strength: strength.md
      - Vehicle, loads, control and range: system.md
      - Export to other tools: export.md
  - Quality:
      - Validation: validation.md
      - Performance: performance.md
      - Limitations: limitations.md
  - Reference:
      - Python API: reference.md
      - Package layout: layout.md
      - Changelog: changelog.md
