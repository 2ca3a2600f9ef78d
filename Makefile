# rocking_monitor: `make demo` runs the node on synthetic deck motion, `make test` the tests.
# Both run `make setup` first, which is idempotent.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
export NUMBA_CACHE_DIR := $(CURDIR)/.numba_cache
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST

.PHONY: setup demo test lint bench report other-toolchain screenshot clean

setup: $(VENV)/.installed
	@bash tools/build_msgs.sh $(VENV)
	@$(PY) -m pip install -q --no-deps --no-build-isolation -e . >/dev/null
	@$(PY) -c "import rocking_monitor.core as c, numpy as np; b=c.Block(1.0,4.0,mu_s=0.35,mu_k=0.3); c.simulate(b, c.Harmonic.paper(b,A_h=3.0,Omega=10.0,A_v=2.5), 1.0); c.simulate(b, c.Sampled(np.arange(3.0), np.zeros(3)), 1.0)"
	@$(PY) -m rocking_monitor.io.warm_up
	@echo "setup done: $(VENV)"

$(VENV)/.installed: requirements.txt constraints.txt
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r requirements.txt -c constraints.txt
	@touch $@

demo: setup
	$(VENV)/bin/rocking-monitor demo --out demo_output

test: setup
	ROS_DOMAIN_ID=$$(( ($$$$ % 100) + 100 )) $(PY) -m pytest -q tests

lint: setup
	$(VENV)/bin/ruff check rocking_monitor tests bench tools

bench: setup
	$(PY) bench/bench_core.py
	$(PY) bench/bench_replay.py
	ROS_DOMAIN_ID=$$(( ($$$$ % 100) + 100 )) $(PY) bench/bench_node.py
	$(PY) bench/bench_sweep.py
	ROS_DOMAIN_ID=$$(( ($$$$ % 100) + 100 )) $(PY) bench/bench_forecast.py

report: setup
	$(PY) tools/write_report.py $(if $(SECOND_SET),--second-set) $(if $(LONG_HORIZON),--long-horizon)

other-toolchain: setup
	$(PY) tools/other_toolchain.py

screenshot: setup
	@command -v chromium >/dev/null || (apt-get install -y -q chromium >/dev/null || sudo apt-get install -y -q chromium)
	mkdir -p demo_output
	ROCKING_SCREENSHOT=$(CURDIR)/demo_output/views.png $(PY) -m pytest -q tests/viz/test_screenshot.py
	@echo "screenshot of the default views: demo_output/views.png"

clean:
	rm -rf build .numba_cache demo_output
