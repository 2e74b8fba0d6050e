# judderlab — needs only python3 (with venv) and make.
#   make test    create .venv if needed, install judderlab[test], run the tests (not the slow ones)
#   make test-slow  the slow tests: the docs' console blocks as written, the wheel in a clean venv,
#                and the larger or end-to-end repeats of checks `make test` runs (each says why)
#   make docs    the documentation site (docs/_build/html; warnings are errors)
#   make demo    the whole pipeline on bundled data: simulate the wear-dynamometer example;
#                synthesise KDK24 records of F6, F8, F9 from the shipped materials, identify
#                them, run the virtual judder bench at 500 rpm on every condition of the
#                shipped and identified materials, launch the C180 (idle governor) with the worst
#                and the best condition (F8 60C, F8 250C), synthesise and rate a measured launch campaign,
#                run a 600-engagement bench programme of F6 with clutch heating, map the
#                bench's stability over damping and friction gradient,
#                and write the HTML report (demo-output/report/report.html); the last line
#                says where it is
#   make bench   time the kernels (benchmarks/bench_kernel.py)
#   make docs    the documentation site (Sphinx: docs/*.md, the API reference, the executed
#                gallery docs/gallery/plot_*.py) into docs/_build/html, warnings as errors;
#                installs judderlab[docs] into .venv first

PYTHON ?= python3
VENV   := .venv
STAMP  := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.docs-installed
DEMO   := demo-output/wear_dyno_engagement.csv
MATERIALS  := src/judderlab/friction/data
IDENTIFIED := demo-output/identify/F6_identified.toml demo-output/identify/F8_identified.toml \
              demo-output/identify/F9_identified.toml

.PHONY: venv test test-slow demo bench docs clean

venv: $(STAMP)

# Re-install only when pyproject.toml changes (the package itself is editable).
$(STAMP): pyproject.toml
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e ".[test]"
	touch $@

# Both cores: tests spread over one worker per CPU, a test file's tests kept on one worker
# (its module fixtures are built once). The slow tests - every console block of the docs
# run as written, the built wheel in a clean venv, and more members, examples or a command
# end to end of checks `make test` already runs - are `make test-slow` (CI runs both).
test: venv
	$(VENV)/bin/python -m pytest -q -n auto --dist loadfile -m "not slow"

# The docs' pages spread over both cores (one test per page); the wheel's tests one group.
test-slow: venv
	$(VENV)/bin/python -m pytest -q -n auto --dist loadgroup -m slow

demo: venv
	$(VENV)/bin/judderlab simulate examples/wear_dyno_engagement.toml --out $(DEMO) --overwrite
	@for m in F6 F8 F9; do \
	  $(VENV)/bin/judderlab dyno-synth --material $(MATERIALS)/gregori2010_$$m.toml --engagements 10 --seed 1 \
	    --out demo-output/identify/$${m}_dyno.tdms --overwrite && \
	  $(VENV)/bin/judderlab identify demo-output/identify/$${m}_dyno.tdms \
	    --out demo-output/identify/$${m}_identified.toml --overwrite --json > /dev/null || exit 1; \
	done
	$(VENV)/bin/judderlab bench $(MATERIALS)/gregori2010_F6.toml $(MATERIALS)/gregori2010_F8.toml \
	  $(MATERIALS)/gregori2010_F9.toml $(IDENTIFIED) --speed 500rpm --out demo-output/bench --overwrite
	@# worst and best case of the bench table above: F8 60C (R = +0.33) and F8 250C (R = -0.33 N*m*s/rad),
	@# on the C180 with an idle governor (with the thesis's constant engine torque F8 60C runs away)
	$(VENV)/bin/judderlab launch examples/vehicles/c180_idle_launch.toml --material $(MATERIALS)/gregori2010_F8.toml \
	  --condition 60C --condition 250C --out demo-output/launch --overwrite
	$(VENV)/bin/judderlab vehicle-synth --launches 12 --out demo-output/campaign/c180_campaign.tdms --overwrite
	$(VENV)/bin/judderlab rate demo-output/campaign/c180_campaign.tdms --out demo-output/rate --overwrite
	$(VENV)/bin/judderlab programme $(MATERIALS)/gregori2010_F6.toml --engagements 600 --out demo-output/programme --overwrite
	$(VENV)/bin/judderlab map --preset bench --x damping=0.01:0.4:12 --y gradient=-0.02:0.02:12 --out demo-output/map --overwrite
	$(VENV)/bin/judderlab report demo-output/bench $(IDENTIFIED) demo-output/launch demo-output/rate \
	  demo-output/programme demo-output/map --out demo-output/report --overwrite
	@echo "demo report: $(CURDIR)/demo-output/report/report.html"

# The docs extra on top of the test install; again only when pyproject.toml changes.
$(DOCS_STAMP): $(STAMP) pyproject.toml
	$(VENV)/bin/python -m pip install --quiet -e ".[test,docs]"
	touch $@

# -W --keep-going: every warning is an error, all of them reported in one run; the gallery's
# examples run in the build (an example that fails fails it).
docs: $(DOCS_STAMP)
	MPLBACKEND=Agg $(VENV)/bin/python -m sphinx -W --keep-going -j auto -q -b html docs docs/_build/html
	@echo "documentation: $(CURDIR)/docs/_build/html/index.html"

bench: venv
	$(VENV)/bin/python benchmarks/bench_kernel.py

# The wheel as a user gets it: built, installed in a clean venv, run outside the source tree.
.PHONY: wheel-check
wheel-check: venv
	$(VENV)/bin/python -m pytest -q -p no:cacheprovider tests/integration/test_wheel.py

clean:  # keeps .venv; `rm -rf .venv` to start from scratch
	rm -rf build dist demo-output .pytest_cache .hypothesis src/*.egg-info
	rm -rf docs/_build docs/generated docs/auto_examples docs/sg_execution_times.rst
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -exec rm -rf {} +
	find . -path ./$(VENV) -prune -o \( -name "*.nbi" -o -name "*.nbc" \) -type f -exec rm -f {} +
