site_name: qsscontrol
site_description: QSS simulation and objective directed control of nonlinear MIMO plants, shown on underwater vehicles
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - Scenarios, results, command line: scenarios.md
      - Controllers side by side: controllers.md
      - Estimation and currents: estimation.md
      - Sweeps and Monte Carlo: sweeps.md
      - Your own plant: own-plant.md
  - Vehicles:
      - NPS AUV II: npsauv.md
      - REMUS 100: remus100.md
  - Results:
      - The paper's manoeuvre: paper-results.md
      - Baselines: baselines.md
      - The comparison matrix: compare_matrix.md
      - Performance: performance.md
  - Reference:
      - Scenario keys: keys.md
      - Python API: api.md
  - Architecture: architecture.md
  - Development: development.md
  - Changelog: changelog.md
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
# The figures and the comparison matrix page, made by the repository's scripts while the site is
# built (docs/hooks/generated.py; into build/docs-generated, none of them in git).
hooks:
  - docs/hooks/generated.py
plugins:
  - search
  # Tables of figures computed from the package while the site is built (docs/macros.py).
  - macros:
      module_name: docs/macros
      render_by_default: false
      on_error_fail: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            show_source: false
            docstring_style: google
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  not_found: warn
# The hook's and the macros' sources, and the bytecode Python caches beside them.
exclude_docs: |
  *.py
  __pycache__/
