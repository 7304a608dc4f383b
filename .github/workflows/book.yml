# The course's static book on GitHub Pages.
#
# Builds with the command a lecturer runs at home, `berkeley book` (berkeley/book.py:
# `npm ci` for the book's own JavaScript, then `jupyter-book build -W`, every notebook
# executed), and publishes book/_build/html. The site loads nothing from another host,
# so the published pages work like the zipped copy (`berkeley book --zip`).
#
# Actions are pinned to commits (the tag in the comment). Checked in the tests by
# zizmor, the workflow linter (tests/test_book.py), since it cannot run here.
name: book

on:
  push:
    branches: [main]
  workflow_dispatch:

# Nothing by default; each job asks for what it needs.
permissions: {}

# One deployment at a time; a newer push does not cancel one that is publishing.
concurrency:
  group: pages
  cancel-in-progress: false

jobs:
  build:
    name: Build the book
    runs-on: ubuntu-24.04
    permissions:
      contents: read # to check out the course
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@11bd71901bbe5b1630ceea73d27597364c9af683 # v4.2.2
        with:
          persist-credentials: false
      - uses: actions/setup-python@a26af69be951a213d495a4c3e4e4022e16d87065 # v5.6.0
        with:
          python-version: "3.12"
      - uses: actions/setup-node@49933ea5288caeca8642d1e84afbd3f7d6820020 # v4.4.0
        with:
          node-version: "20"
      - name: Install the course with the book's tools
        run: python -m pip install -e '.[book]'
      - name: Build the book (every notebook executed)
        run: berkeley book
      - uses: actions/upload-pages-artifact@56afc609e74202658d3ffba0e8f6dda462b719fa # v3.0.1
        with:
          path: book/_build/html

  deploy:
    name: Publish on GitHub Pages
    needs: build
    runs-on: ubuntu-24.04
    permissions:
      pages: write # to publish the uploaded site
      id-token: write # deploy-pages proves with it that this workflow made the site
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@d6db90164ac5ed86f2b6aed7e0febac5b3c0c03e # v4.0.5
