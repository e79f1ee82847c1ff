# The documentation site: `make docs` builds it into site/ (`mkdocs build --strict`, also run by
# tests/test_docs.py). Pages link to files of the checkout outside docs/ (suites, results,
# code); the site cannot serve those, so such links are reported as info, not warnings.
site_name: vessel-harness
docs_dir: docs
site_dir: site
theme:
  name: material
  features: [navigation.sections, navigation.top, content.code.copy]
markdown_extensions:
  - admonition
  - tables
  - toc: {permalink: true}
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options: {show_source: false, docstring_style: sphinx, show_root_heading: true}
validation:
  links:
    not_found: info
    unrecognized_links: info
    absolute_links: info
    anchors: warn
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - How-to guides:
      - Your plugin: plugins.md
      - Maps and your harbour: maps.md
      - AIS data, traffic, many vessels: multi-vessel.md
      - Offline datasets: datasets.md
      - Submitting to the benchmark: submit.md
  - Reference:
      - Commands: reference/cli.md
      - Suite files: reference/suites.md
      - Results folders: reference/results.md
      - Limits and errors: reference/limits.md
      - Rules of the road: reference/colregs.md
      - Public API: reference/api.md
      - Environments: environments.md
      - Agents: agents.md
      - Planners: planners.md
  - Explanation:
      - The paper, and what is reproduced: explanation/paper.md
      - What the metrics measure: explanation/metrics.md
      - Statistics: explanation/statistics.md
      - Results against the paper: results.md
      - Architecture: architecture.md
      - Benchmarks, CI time, Ray, GPUs: benchmarks.md
  - Lab notes:
      - Defaults over 5 seeds (2026-12-23): lab-notes/2026-12-23-defaults-over-seeds.md
      - Learning tests (2026-12-24): lab-notes/2026-12-24-learning-tests.md
      - Claims on reporting seeds (2026-12-24): lab-notes/2026-12-24-claims-on-reporting-seeds.md
