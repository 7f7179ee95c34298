# The manual: `mkdocs build --strict` (tests/test_docs.py builds it and opens every page in
# headless Chromium); `mkdocs serve` to read it while writing. Install: pip install -e '.[docs]'
site_name: baxter-imitate
site_description: Third-person visual imitation on a MuJoCo Baxter, after Sharma, Pathak and Gupta (NeurIPS 2019)
docs_dir: docs
# pages are name.html files, so the built site also reads from the disk (file://)
use_directory_urls: false
exclude_docs: |
  *.py
  __pycache__/

theme:
  name: material
  font: false  # no web fonts: nothing is fetched when a page opens
  features:
    - navigation.indexes
    - content.code.copy

# docs/hooks.py maps the installed package's layout (envs/ is baxter_imitate.envs) for the
# API reference; docs/gen_pages.py writes the pages made from the code
hooks:
  - docs/hooks.py

plugins:
  - search
  - gen-files:
      scripts:
        - docs/gen_pages.py
  - literate-nav:
      nav_file: SUMMARY.md
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [build/docs-api-src]  # written by docs/hooks.py
          options:
            extensions:
              - docs/rst_roles.py:RstRoles  # Sphinx roles as links or code
            docstring_style: google
            docstring_options:
              warn_missing_types: false
            show_source: false
            show_if_no_docstring: true  # every public name, so every cross-reference lands
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Environments: envs/
  - The simulated world: world.md
  - Dataset: dataset.md
  - Learning:
      - learning.md
      - Recipes: recipes.md
      - Baselines: baselines.md
  - Evaluation: evaluation.md
  - Benchmarks: benchmarks.md
  - Results: results.md
  - API reference: reference/
