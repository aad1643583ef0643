# The only entry point for humans and CI. `make help` lists the targets.
# Everything builds in release: cargo test, the wheel and the benches share one build of the
# dependencies (Rapier takes minutes to compile here).
SHELL := /bin/bash
PYTHON ?= python
CARGO ?= cargo
CARGO_PROFILE ?= --release

.PHONY: help install build fmt lint test-rust test-python test bench stubs all

help: ## list the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  %-12s %s\n", $$1, $$2}'

install: ## build the extension (release) and install primimit with its dev extra
	$(PYTHON) -m pip install --quiet --disable-pip-version-check ".[dev]"

build: ## build the Rust core and the extension module without installing
	$(CARGO) build $(CARGO_PROFILE) --features python

fmt: ## format Rust and Python sources
	$(CARGO) fmt
	$(PYTHON) -m ruff format python tests benches tools
	$(PYTHON) -m ruff check --fix python tests benches tools

lint: ## formatting, clippy, rustdoc, ruff, mypy --strict and the stub check
	$(CARGO) fmt --check
	$(CARGO) clippy $(CARGO_PROFILE) --all-targets --all-features -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc $(CARGO_PROFILE) --no-deps --quiet
	$(PYTHON) -m ruff format --check python tests benches tools
	$(PYTHON) -m ruff check python tests benches tools
	$(PYTHON) -m mypy
	$(MAKE) --no-print-directory stubs

stubs: ## check python/primimit/_core.pyi against the installed native module
	cd "$$(mktemp -d)" && $(PYTHON) -m mypy.stubtest primimit._core --allowlist $(CURDIR)/.stubtest-allowlist

test-rust: ## cargo tests (unit, integration, doc) without Python
	# --lib --tests: the benches are built by `make lint`'s clippy and run by `make bench`
	$(CARGO) test $(CARGO_PROFILE) --lib --tests
	$(CARGO) test $(CARGO_PROFILE) --doc

test-python: ## pytest on the installed package (run `make install` first), on every core
	$(PYTHON) -m pytest -q -rs -n auto --dist loadfile

test: test-rust test-python ## every test: Rust then Python

bench: ## criterion benches and the Python benches (slow; not part of test)
	$(CARGO) bench --bench core
	$(CARGO) bench --bench sim
	$(PYTHON) -m pytest -q benches/python --benchmark-only -p no:cacheprovider

all: install lint test ## install, lint and test, as CI does
