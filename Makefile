# Thin wrapper: every target installs what is missing, configures, builds.
BUILD ?= build
JOBS ?= $(shell nproc)
.PHONY: deps build demo test bench clean

deps:
	@bash scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	@$(BUILD)/pipelines/wovenform form data/scenes/square_box.json -o out/demo
	@echo "demo: results in out/demo (summary.json, history.csv, elements.csv, result.xdmf for ParaView, shear_angle.png)"

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	@$(BUILD)/pipelines/wovenform_bench

clean:
	@rm -rf $(BUILD) out
