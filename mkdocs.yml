site_name: cpgdraw
site_description: Learning of Central Pattern Generator coordination in robot drawing, on MuJoCo and Gymnasium
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
nav:
  - Start: index.md
  - Results: results.md
  - Drawing quality: quality.md
  - Learning on the robot: robot-learning.md
  - A NAO: nao.md
  - The page: web.md
  - RL baseline: rl.md
  - Studies: studies.md
  - Reliability: reliability.md
  - Findings: findings.md
  - Design: design.md
  - API:
      - drawing: api/drawing.md
      - robots: api/robots.md
      - robot_learning: api/robot_learning.md
      - studies: api/studies.md
      - transfer: api/transfer.md
      - envs: api/envs.md
      - perception: api/perception.md
      - cpg: api/cpg.md
      - web: api/web.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            show_root_heading: true
            docstring_style: google
            show_if_no_docstring: false
            heading_level: 2
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
