site_name: tol, the Triangle of Life
site_description: Modular robots that evolve in body and brain and learn to walk towards a target
docs_dir: docs
exclude_docs: |
  hooks.py
strict: true
theme:
  name: material
  font: false  # built offline: no web fonts
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Install: install.md
  - Tutorials:
      - Your first experiment: tutorials/first-experiment.md
      - A robot of your own: tutorials/your-own-robot.md
      - A lineage in a notebook: tutorials/lineage-notebook.md
  - How-to guides:
      - Run a study: how-to/study.md
      - Run a comparison: how-to/comparison.md
      - Watch a gait in 3-D: how-to/view.md
      - Use PostgreSQL: how-to/postgresql.md
      - Run on a Ray cluster: how-to/ray.md
      - Extend tol: how-to/extending.md
  - Reference:
      - Commands: reference/cli.md
      - Settings: reference/settings.md
      - Database schema: reference/schema.md
      - Python API: reference/api.md
  - Explanation:
      - The Triangle of Life in tol: explanation/triangle.md
      - The BEA and its ES: explanation/bea.md
      - Where tol differs from the paper: explanation/differences.md
      - When things go wrong: explanation/failures.md
  - Results:
      - The paper's comparison: results/comparison.md
      - "The BEA's switch": results/switch.md
      - Studies: results/studies.md
      - Bodies evolution found: results/bodies.md
      - Speed: results/speed.md
      - Measurements and their readings: results/measured.md
  - Changelog: changelog.md
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight  # code blocks with a title: the file a page asks you to save
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: ["."]
          options:
            show_source: false
            members_order: source
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            heading_level: 3
extra_css:
  - css/tables.css
hooks:
  - docs/hooks.py
