# Everything a newcomer needs: `make demo` and `make test` set themselves up.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test test-slow test-slurm bench lint-examples clean pddlstream paper docs

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/python -m tampddl.demo

test: $(STAMP)
	$(BIN)/python -m pytest -q

test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow

# The campaign's Slurm path for real (docs/benchmarks.md): a one-node Slurm on this machine
# (installed from apt when missing, root only), 8 runs submitted with experiment.py --slurm,
# the same 8 run locally, outcomes compared. The daemons it started are stopped on any exit.
test-slurm: $(STAMP)
	$(BIN)/python benchmarks/lab/slurm_check.py

# The documentation site (mkdocs.yml over docs/) into site/; the docs extra installs MkDocs.
DOCS_STAMP := $(VENV)/.installed-docs
$(DOCS_STAMP): $(STAMP)
	$(BIN)/pip install --quiet -e '.[dev,docs]'
	touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

bench: $(STAMP)
	$(BIN)/python benchmarks/parse_corpus.py
	$(BIN)/python benchmarks/collision.py

# The benchmark campaign on Downward Lab and the paper's Table 2 and Figure 3
# (docs/benchmarks.md): the first two small-grid instances of each domain, 2D and 3D, at 60 s
# per run by default (112 runs); PAPER_ARGS=--full for the paper's grids at 1800 s. Results land in
# docs/results/campaign (or full). Lab comes with the dev extra.
PAPER_ARGS ?= --instances 2
paper: $(STAMP)
	$(BIN)/python benchmarks/lab/experiment.py $(PAPER_ARGS) --all

# PDDLStream (not on the package index): `make pddlstream` builds it with its Fast Downward
# fork into PDDLSTREAM_HOME, outside the source tree; export the same PDDLSTREAM_HOME for
# tampddl. The sources may be a local copy: make pddlstream PDDLSTREAM_REPO=/path/to/git ...
PDDLSTREAM_HOME     ?= $(HOME)/.local/share/tampddl/pddlstream
PDDLSTREAM_REPO     ?= https://github.com/caelan/pddlstream.git
PDDLSTREAM_COMMIT   ?= 2c7d6f5
DOWNWARD_REPO       ?= https://github.com/caelan/downward.git
DOWNWARD_COMMIT     ?= 11e98c5

pddlstream:
	sh scripts/build_pddlstream.sh '$(PDDLSTREAM_HOME)' '$(PDDLSTREAM_REPO)' \
	  '$(PDDLSTREAM_COMMIT)' '$(DOWNWARD_REPO)' '$(DOWNWARD_COMMIT)'

clean:
	rm -rf $(VENV) out site
