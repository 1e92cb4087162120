# Thin wrapper: every target installs what is missing, configures, builds.
BUILD ?= build
JOBS ?= $(shell nproc)
.PHONY: deps configure build demo test bench clean

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

demo: configure
	@cmake --build $(BUILD) -j $(JOBS) --target wovenform
	@$(BUILD)/pipelines/wovenform form data/scenes/square_box.json -o out/demo
	@echo "demo: results in out/demo (summary.json, history.csv, elements.csv, result.xdmf for ParaView, shear_angle.png)"

# Tests run $(JOBS) at a time; each test process has a temp dir of its own
# (tests/support/private_tmpdir.cpp).
test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: configure
	@cmake --build $(BUILD) -j $(JOBS) --target wovenform_bench
	@$(BUILD)/pipelines/wovenform_bench

clean:
	@rm -rf $(BUILD) out
