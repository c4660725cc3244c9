# The two commands of the README:
#   make run   - set up everything that is missing, then the main job: render the default scene,
#                validate the quick scene against Mitsuba and write the HTML report (--quick)
#   make test  - set up everything that is missing, then the test suite
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.vpt-built
CPP_SOURCES := $(shell find vulkan_pt/cpp -name '*.cpp' -o -name '*.h') vulkan_pt/shaders/include/host_device.h \
               CMakeLists.txt pyproject.toml

.PHONY: run test test-fast setup build lint bench bench-compare clean references

setup:
	bash scripts/bootstrap.sh

# Rebuild the C++ extension when its sources change (editable install, persistent build dir).
$(STAMP): $(CPP_SOURCES) | setup
	@echo "setup: build and install the project (editable)"
	@mkdir -p build
	@$(PY) -m pip install -q --no-build-isolation -e ".[dev]" >build/install.log 2>&1 || { \
	  echo "setup: step 'editable install' failed: $$(grep -v '^ *$$' build/install.log | tail -n 1)" \
	       "(full log: build/install.log)" >&2; exit 1; }
	@touch $(STAMP)

build: setup $(STAMP)

# The main job: seconds for the render (16 spp at the manifest's 256x256), minutes in all
# (docs/report.md, "The quick subset", has the measured figures).
run: build
	$(VENV)/bin/vpt render scenes/default.json --spp 16 -o out/default.exr --stats-json out/default.json
	$(VENV)/bin/vpt report --quick -o reports/out
	@echo "make run: report at $(CURDIR)/reports/out/index.html"

# The verdict tests' Mitsuba references persist across runs in the user's cache (content-addressed:
# a hit is a render of the very request a miss would render; tests/helpers/fixtures.py says why).
TEST_REFERENCE_CACHE ?= $(or $(VPT_TEST_REFERENCE_CACHE),$(or $(XDG_CACHE_HOME),$(HOME)/.cache)/vpt/test-references)

test: build
	$(VENV)/bin/ruff check .
	VPT_TEST_REFERENCE_CACHE="$(TEST_REFERENCE_CACHE)" $(PY) -m pytest -q -ra

# The inner loop's tier: every test not marked slow (tests/conftest.py puts the verdict, catalogue
# and stress markers there too); `make test` (CI) still runs all of them.
test-fast: build
	$(VENV)/bin/ruff check .
	VPT_TEST_REFERENCE_CACHE="$(TEST_REFERENCE_CACHE)" $(PY) -m pytest -q -ra -m "not slow"

# Every Mitsuba reference `vpt validate` needs for the corpus, rendered once into $VPT_CACHE_DIR
references: build
	$(VENV)/bin/vpt references --build

bench: build
	$(VENV)/bin/vpt bench --json out/bench.json

# the Vulkan pass against Mitsuba on the corpus, with the pre-speed-work configuration beside it
# (docs/performance.md)
bench-compare: build
	$(VENV)/bin/vpt bench --compare --before --json docs/figures/bench_compare.json

clean:
	rm -rf build out $(STAMP)
