site_name: sloshsph
site_description: Weakly-compressible SPH for liquid sloshing in moving tanks, with the SPH-Coulomb wall boundary
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks/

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
      toggle:
        icon: material/brightness-7
        name: dark mode
    - scheme: slate
      primary: indigo
      toggle:
        icon: material/brightness-4
        name: light mode

hooks:
  - docs/hooks/generate.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            separate_signature: true
            show_signature_annotations: true
            filters: ["!^_"]
            extensions:
              - docs/hooks/sphinx_roles.py:SphinxRoles

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - footnotes
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: [.]
      check_paths: true

validation:
  omitted_files: warn  # every page is in the nav (the validation pages are added by the hook)
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - Running cases: running.md
      - Walls and schemes: walls-and-schemes.md
      - Three dimensions: three-dimensions.md
      - Structures and TLDs: structures.md
      - Studies, ensembles and optimisation: studies.md
      - Outputs and long runs: outputs.md
  - Reference:
      - Case file: reference/case-file.md
      - Command line: reference/cli.md
      - Built-in cases: reference/cases.md
      - Python API: reference/api.md
  - Validation:
      - Gallery: validation/index.md  # the hook adds one page per case after this one
  - Performance:
      - Performance: performance.md
      - Benchmark results: benchmarks.md
  - Design: design.md
  - Changelog: changelog.md
  - How to cite: citing.md
