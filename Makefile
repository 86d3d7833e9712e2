# wheelsqueal: the pipeline as a Make DAG. `make help` lists the targets.
#
# Every result is a file; its prerequisites are the source files its command imports
# (derived, see DEPS_MK below) and its input files, so editing a geometry file or a
# module rebuilds exactly what depends on it. Stage rules live in mk/<stage>.mk, one
# per stage, and mk/cases/ (the chain built once per operating case).

SHELL := /bin/bash
# No .DELETE_ON_ERROR: every stage validates its inputs and computes everything
# before it writes, and writes each file atomically (pipeline.core.io: a temporary file
# in the same folder, then os.replace), so a failed or interrupted recipe cannot
# leave a half-written file, and deleting the outputs of a failed group would only
# destroy the previous good results. For the same reason every result is precious:
# an interrupt (Ctrl-C) does not make make delete what a stage already replaced.
.SUFFIXES:
.DEFAULT_GOAL := help
# Independent recipes run side by side, one per core (`make JOBS=1 ...` runs them one at a
# time). Every step prints its own prefixed progress lines, so the log stays readable.
CORES := $(shell nproc 2>/dev/null || echo 1)
JOBS ?= $(CORES)
MAKEFLAGS += -j$(JOBS)
# numpy's and scipy's BLAS (OpenBLAS) threads per recipe: the JOBS recipes that run side by
# side share the cores, so each gets cores / JOBS threads, at least one (`make
# BLAS_THREADS=n` to choose). The recipes' dense problems have a few hundred unknowns and
# gain nothing from more threads, which would only spin-wait beside the other recipes.
BLAS_THREADS ?= $(shell echo $$(( $(CORES) / $(JOBS) > 1 ? $(CORES) / $(JOBS) : 1 )))
export OPENBLAS_NUM_THREADS := $(BLAS_THREADS)

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
ENV    := $(VENV)/.installed
R      := results
FIG    := $(R)/figures

# Prerequisites derived from the imports: SRC.<stage>.<action> lists the source files the
# command `python -m pipeline <stage> <action>` runs (pipeline/core/deps.py). Regenerated
# on every invocation (a fraction of a second, standard library only); rewritten only when
# an import changed.
DEPS_MK := $(R)/.make/deps.mk
$(if $(shell $(PYTHON) -m pipeline.core.deps $(DEPS_MK) || echo fail),$(error pipeline/core/deps.py failed))
include $(DEPS_MK)
# the command every stage rule calls. It does not run an action again when the rule's
# prerequisites, which make exports to it, are unchanged in content since its last
# successful run (a file touched or saved again with the same bytes): it touches the
# outputs instead (pipeline/core/memo.py). PIPE_RUN always runs (the benchmarks, which
# measure time); so does every command under `make -B` or MEMO=0.
PIPE     := $(PY) -m pipeline
PIPE_RUN := env MEMO=0 $(PIPE)
export MEMO_PREREQS = $^
export MEMO_DIR := $(R)/.make/memo

# Each mk/*.mk adds its final files to these (GROUPED: the members of grouped rules,
# KEEP: the target patterns of its pattern rules and its results named in no other list).
GROUPED       :=
KEEP      :=
ALL_TARGETS   :=
BENCH_TARGETS :=
CONV_TARGETS  :=
VERIFY_TARGETS :=

# The virtual environment, bootstrapped from pyproject.toml on first use.
$(ENV): pyproject.toml
	@echo "== bootstrapping $(VENV) from pyproject.toml (first run only)"
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --disable-pip-version-check -e '.[dev]'
	@touch $@

include $(sort $(wildcard mk/*.mk))
# the per-operating-case chain uses the variables of the stage files above
include mk/cases/chain.mk

# Make deletes the target of an interrupted recipe (and every other member of a grouped
# one) unless it is precious. A pattern in .PRECIOUS covers only the pattern rules with
# that very target pattern, so the pattern rules' own patterns are listed (KEEP),
# beside every named result and group member (tests/test_reliability.py checks that no
# rule under results/ is left out).
.PRECIOUS: $(GROUPED) $(KEEP) $(ALL_TARGETS) $(BENCH_TARGETS) $(CONV_TARGETS) \
  $(VERIFY_TARGETS)

.PHONY: all test test-slow lint bench convergence help clean clean-all env

all: $(ALL_TARGETS) ## the whole study: every figure, table, summary and the report (a few minutes on 2 cores; the first run also builds .venv)

env: $(ENV) ## only create the virtual environment

test: $(ENV) ## the test suite (coarse meshes, short transients; a few minutes)
	$(PY) -m pytest -q -m "not slow"

test-slow: $(ENV) ## the longer checks marked slow (finer meshes); not part of make test
	$(PY) -m pytest -q -m slow

lint: $(ENV) ## ruff on the package and the tests
	$(VENV)/bin/ruff check pipeline geometry tests

# the benchmarks one at a time (side by side they would time each other), after the study
# they copy or read is up to date; then the cost of an iteration, timed with make's own
# job count (not JOBS=1); then the report that shows them
bench: | $(ENV) ## timings and peak memory in results/bench/<stage>.json, then the report with them (several minutes after make all)
	@$(MAKE) --no-print-directory all
	@$(MAKE) --no-print-directory JOBS=1 $(BENCH_TARGETS)
	@$(MAKE) --no-print-directory iterate
	@$(MAKE) --no-print-directory report

convergence: $(CONV_TARGETS) ## mesh and time-step convergence studies (observed orders; ~12 min with -j2, 9 GB)
	@if [ -f $(REPORT) ]; then $(PIPE_RUN) $(REPORT_ARGS); fi

help: ## this list
	@echo "wheelsqueal: railway wheel squeal with piezoelectric shunts"
	@awk '/^[$$()a-zA-Z0-9_\/.%-][$$()a-zA-Z0-9_\/.% &-]*:/ && !/^[^:]*[:?+]?=/ \
	        {t = $$0; sub(/ *&?:.*/, "", t); sub(/ .*/, "", t)} \
	      /## / && !/^\t/ && !/^#/ && t != "" {d = $$0; sub(/.*## /, "", d); \
	        gsub(/\$$\(FIG\)/, "$(FIG)", t); gsub(/\$$\(R\)/, "$(R)", t); \
	        printf "  %-40s %s\n", t, d; t = ""} \
	      !/\\$$/ && !/^[$$()a-zA-Z0-9_\/.%-][$$()a-zA-Z0-9_\/.% &-]*:/ {t = ""}' $(MAKEFILE_LIST)

clean: ## remove cheap results (figures, report, bench); keeps meshes and modal solves
	rm -rf $(FIG) $(R)/bench $(R)/report.md $(R)/report.html

clean-all: ## remove every result (the venv stays)
	rm -rf $(R)/*/ $(R)/report.*
