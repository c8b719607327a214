# Two entry points for a fresh machine (see README):  make demo   and   make test
# Each creates its own virtual environment in .venv and installs graspds into it.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= demo-out

.PHONY: demo test bench-lasa docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Core + sim extra (MuJoCo and the robosuite robot models, installed without its
# dependencies: robosuite itself is never imported).
$(VENV)/.installed-run: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[sim]"
	$(BIN)/python -m pip install --quiet --no-deps robosuite==1.5.2
	touch $@

$(VENV)/.installed-test: pyproject.toml $(VENV)/.installed-run
	$(BIN)/python -m pip install --quiet -e ".[sim,planning,bench,dist,test]"
	touch $@

demo: $(VENV)/.installed-run
	$(BIN)/graspds demo --out $(OUT)

test: $(VENV)/.installed-test
	$(BIN)/python -m pytest -q

bench-lasa: $(VENV)/.installed-run
	$(BIN)/graspds bench lasa --protocol dsopt --methods gmr,seds --shapes all --json bench-out/lasa.json --plots bench-out/lasa

docs: $(VENV)/.installed-run
	$(BIN)/python -m pip install --quiet -e ".[docs,bench]"
	$(BIN)/python -m pdoc graspds graspds.data graspds.mixtures graspds.ds graspds.svm graspds.coupled graspds.constraints graspds.sim graspds.metrics graspds.io graspds.bench -o site

clean:
	rm -rf $(VENV) $(OUT) bench-out site
