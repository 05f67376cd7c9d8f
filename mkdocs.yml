# The documentation site: `mkdocs serve` (live preview), `mkdocs build --strict` (CI).
# Install its tools with the docs extra: pip install -e ".[docs]" (scripts/setup.sh does).
site_name: ase-study
site_description: A browser-served platform for user studies of assisted perception (ASE).
docs_dir: docs
site_dir: site
strict: true
# every broken link or anchor is a warning, so --strict fails on it
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - navigation.footer
    - search.highlight
    - content.code.copy
  palette:
    - scheme: default
      toggle: {icon: material/brightness-7, name: Dark mode}
    - scheme: slate
      toggle: {icon: material/brightness-4, name: Light mode}

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  # docs/gen_pages.py writes, at build time only: the protocol reference (from the pydantic
  # models), the CLI reference (from the argparse parser), "Write a domain" (the FrozenLake
  # example's README, examples/frozenlake/README.md) and the participant screenshots
  # (from the browser tests' artifacts/, or a placeholder where a test has not run)
  - gen-files:
      scripts:
        - docs/gen_pages.py
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: ["."]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            heading_level: 2

nav:
  - Home: index.md
  - Quick start: quickstart.md
  - Experimenter's guide:
      - guide/index.md
      - Protocols: guide/protocols.md
      - Dry runs and simulations: guide/dry-runs.md
      - Serving a study: guide/serving.md
      - Links, crowdsourcing, consent, screening: guide/participants.md
      - TLS and reverse proxies: guide/tls.md
      - PostgreSQL (several servers): guide/postgresql.md
      - Load-testing a deployment: guide/load-testing.md
      - The experimenter's page: guide/monitoring.md
      - Data, export and replay: guide/data.md
      - Analysis and power: guide/analysis.md
  - The participant's view: participant.md
  - Domains:
      - domains/index.md
      - 2D navigation (gridnav): domains/gridnav.md
      - Lunar Lander tilt (lander): domains/lander.md
      - MNIST under a bandwidth limit (mnist): domains/mnist.md
      - Indoor navigation (indoor): domains/indoor.md
      - Car Racing with delay (carracing): domains/carracing.md
      - In the model family and outside it: domains/family.md
  - Domain author's guide:
      - Write a domain: write-a-domain.md
      - The domain contract: authoring.md
  - Analysis guide: analysis.md
  - Architecture: architecture.md
  - Benchmarks: benchmarks.md
  - Reference:
      - Protocol reference: reference/protocol.md
      - CLI reference: reference/cli.md
      - API:
          - assistant: reference/api/assistant.md
          - domains: reference/api/domains.md
          - sessions: reference/api/sessions.md
          - study_app: reference/api/study_app.md
  - Project:
      - Contributing: contributing.md
      - Changelog: changelog.md
      - License: license.md
