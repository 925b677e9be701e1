# The documentation site: `make docs` builds it into site/, `make test` builds it --strict
# (a broken link, a missing page or a failing hook fails the tests).
site_name: Ontogeny
site_description: Physics-based character controllers grown offline as developmental hierarchies, emitted as allocation-free C
docs_dir: docs
site_dir: site
use_directory_urls: false  # site/ opens from the disk (file://) as well as from a server

theme:
  name: material
  font: false  # no web fonts fetched: the site builds and reads offline
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - toc.follow

markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc:
      permalink: true

# Pages made from the code at build time, so they cannot drift from it.
hooks:
  - docs/hooks/spec_reference.py
  - docs/hooks/c_reference.py

# The records' sub-pages: reached through the links of the pages in the navigation.
not_in_nav: |
  */*/robustness.md
  step-reflex/scan.md
  step-reflex/fine/scan.md
  walking-report/walk_report.md
  walking-report/character/walk_report.md

exclude_docs: |
  hooks/
  *.pyc

validation:
  nav:
    omitted_files: info
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Shipped controllers: shipped-controllers.md
  - Concepts: concepts.md
  - Guides:
      - Training a hierarchy: training.md
      - Sweeps on Ray: sweeps.md
      - Engines (MuJoCo, Bullet): engines.md
      - The harness and real-time timing: harness.md
      - Robustness and push recovery: robustness.md
      - Push recovery in depth: push-recovery.md
      - Walking: walking.md
      - Muscles: muscles.md
  - Reference:
      - Spec reference: spec-reference.md
      - Generated C reference: generated-c.md
      - Package layout: package-layout.md
  - Results:
      - The thesis experiment: experiment.md
      - Performance: performance.md
      - Project status: status.md
      - Research notes: research-notes.md
      - Stepping priors (record): research/stepping-priors.md
  - Records:
      - Robustness, shipped controllers: robustness/robustness.md
      - Robustness, recovery and the 1bac647 standing: robustness-recovery/robustness.md
      - Robustness, recovery-cma: robustness-recovery-cma/robustness.md
      - Robustness, recovery-cma-reflex: robustness-recovery-cma-reflex/robustness.md
      - Random pushes, recovery-cma-reflex: robustness-random/recovery-cma-reflex/random.md
      - Random pushes, reaching: robustness-random/reaching/random.md
      - Random pushes, recovery-cma: robustness-random/recovery-cma/random.md
      - Random pushes, stepping: robustness-random/stepping/random.md
      - Random pushes, stepping, 12 s: robustness-random/stepping-12s/random.md
      - Random pushes, stepping, model variants: robustness-random/stepping-variants/random.md
      - Random pushes, stepping, Bullet: robustness-random/stepping-bullet/random.md
      - Random pushes while walking 1 m/s, walking: robustness-random/walking-1mps/random.md
      - Random pushes, stepping (the sole-path law): robustness-random/stepping-sole-path/random.md
      - Random pushes, stepping (the sole-path law), model variants: robustness-random/stepping-sole-path-variants/random.md
      - Random pushes, stepping (the sole-path law), Bullet: robustness-random/stepping-sole-path-bullet/random.md
      - The closed-loop stepper (work in progress): stepper/README.md
      - The step reflex: step-reflex/README.md
      - Push feasibility probe: push-feasibility/README.md
      - Experiment (old trainer) report: experiment/report.md
      - Experiment (after the mend) report: experiment-mend/report.md
      - Muscle controllers report: muscles-report/report.md
      - Sweep report: sweep/sweep.md
