site_name: tampddl
site_description: Task and motion planning problems in PDDL with path constraints
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
hooks:
  - scripts/docs_hooks.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            show_root_heading: true
            heading_level: 2
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
      # GitHub's anchors, so a link works on GitHub and on the site alike
      slugify: !!python/object/apply:pymdownx.slugs.slugify {kwds: {case: lower}}
  - pymdownx.highlight
  - pymdownx.superfences
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - Language: language.md
  - Manifest: manifest.md
  - Solving:
      - solving.md
      - PDDLStream: pddlstream.md
  - Motion: motion.md
  - Benchmarks: benchmarks.md
  - Results:
      - results.md
      - performance.md
      - status.md
  - Editors: editors.md
  - Diagnostics:
      - diagnostics.md
      - Codes: codes.md
  - Commands: commands.md
  - API: api.md
  - Architecture: architecture.md
  - Design: design.md
