#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder's image (Ubuntu).
# The zip holds this file, run_autograder, and a copy of the repository as berkeley/
# (so it lands in /autograder/source/berkeley); the package is installed from it as a
# plain, non-editable install.
set -euo pipefail
SOURCE="${AUTOGRADER_ROOT:-/autograder}/source"
apt-get update -qq
# bubblewrap: the sandbox each submission runs in (berkeley grade falls back to child
# processes, and says so, where it cannot make its namespaces)
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3 python3-venv python3-pip bubblewrap
python3 -m venv /opt/berkeley
/opt/berkeley/bin/pip install -q "$SOURCE/berkeley"
