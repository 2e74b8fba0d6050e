# judderlab — needs only python3 (with venv) and make.
#   make test    create .venv if needed, install judderlab[test], run the tests
#   make demo    simulate the wear-dynamometer example, run the virtual judder bench on
#                the thesis materials, synthesise a KDK24 record of F8, identify it and
#                bench the identified material; write demo-output/
#   make bench   time the kernels (benchmarks/bench_kernel.py)

PYTHON ?= python3
VENV   := .venv
STAMP  := $(VENV)/.installed
DEMO   := demo-output/wear_dyno_engagement.csv

.PHONY: venv test demo bench clean

venv: $(STAMP)

# Re-install only when pyproject.toml changes (the package itself is editable).
$(STAMP): pyproject.toml
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e ".[test]"
	touch $@

test: venv
	$(VENV)/bin/python -m pytest -q

demo: venv
	$(VENV)/bin/judderlab simulate examples/wear_dyno_engagement.toml --out $(DEMO)
	@echo "demo output written to $(CURDIR)/$(DEMO)"
	$(VENV)/bin/judderlab bench --speed 200rpm --speed 500rpm --speed 800rpm --out demo-output/bench
	@echo "virtual bench results (R factor table, time traces, plots) written to $(CURDIR)/demo-output/bench"
	$(VENV)/bin/judderlab dyno-synth --material src/judderlab/friction/data/gregori2010_F8.toml --engagements 10 --seed 1 --out demo-output/identify/F8_dyno.tdms --overwrite
	$(VENV)/bin/judderlab identify demo-output/identify/F8_dyno.tdms --out demo-output/identify/F8_identified.toml --overwrite
	$(VENV)/bin/judderlab bench demo-output/identify/F8_identified.toml
	@echo "synthetic KDK24 record, identified material and its bench run in $(CURDIR)/demo-output/identify"

bench: venv
	$(VENV)/bin/python benchmarks/bench_kernel.py

clean:  # keeps .venv; `rm -rf .venv` to start from scratch
	rm -rf build dist demo-output .pytest_cache .hypothesis src/*.egg-info
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -exec rm -rf {} +
	find . -path ./$(VENV) -prune -o \( -name "*.nbi" -o -name "*.nbc" \) -type f -exec rm -f {} +
