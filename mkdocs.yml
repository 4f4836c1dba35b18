site_name: mprrt
site_description: Kinodynamically feasible path planning for mobile robots with motion primitives
docs_dir: docs
site_dir: site
strict: true
# The griffe extension that the API reference loads is code, not a page.
exclude_docs: |
  _griffe/
# Broken links and anchors fail the build (make docs and make test build with --strict).
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
theme:
  name: material
  # No web fonts: the site builds and reads offline.
  font: false
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - How-to guides:
      - Plan on a ROS map: howto/ros-maps.md
      - MovingAI maps and scenarios: howto/movingai.md
      - "A real robot: footprints, lattice files, reversing": howto/real-robots.md
      - Primitives for your own robot: howto/own-primitives.md
      - Run a benchmark sweep: howto/bench.md
      - Sweeps on a Dask cluster: howto/dask.md
      - Large maps: howto/large-maps.md
  - Command line: cli.md
  - Python API: python.md
  - File formats: formats.md
  - Planners and guarantees: planners.md
  - Benchmarks: benchmarks.md
  - Architecture: architecture.md
  - Glossary: glossary.md
  - Changelog: changelog.md
  - API reference:
      - mprrt: reference/mprrt.md
      - mprrt.planning: reference/planning.md
      - mprrt.primitives: reference/primitives.md
      - mprrt.world: reference/world.md
      - mprrt.validate: reference/validate.md
      - mprrt.pathfile: reference/pathfile.md
      - mprrt.viz: reference/viz.md
      - mprrt.bench: reference/bench.md
      - mprrt.se2: reference/se2.md
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.snippets:
      # CHANGELOG.md lives at the repository's root; the changelog page includes it.
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              # the docstrings' :func:`...` roles render as code (docs/_griffe/sphinx_roles.py)
              - docs/_griffe/sphinx_roles.py:SphinxRoles
            docstring_style: numpy
            # mprrt.__all__ (and each subpackage's) decides what is public.
            filters: public
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
