# conifer — the user's entry point. `make demo` and `make test` do all the set-up.
BUILD ?= build
PRESET_FLAGS ?= -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
JOBS ?= $(shell nproc)

.PHONY: setup configure build demo test test-asan update-golden bench fuzz clean

setup:
	@./scripts/setup.sh

$(BUILD)/build.ninja:
	@$(MAKE) --no-print-directory setup
	cmake -S . -B $(BUILD) $(PRESET_FLAGS)

configure: $(BUILD)/build.ninja

build: setup configure
	cmake --build $(BUILD) -j $(JOBS)

# Renders the default forest to out/demo.png, then opens the viewer when there is a display
# (never under CI).
demo: build
	@mkdir -p out
	./$(BUILD)/conifer render -o out/demo.png --stats
	@echo "wrote out/demo.png"
	@if [ -z "$$CI" ] && { [ -n "$$DISPLAY" ] || [ -n "$$WAYLAND_DISPLAY" ]; }; then \
		./$(BUILD)/conifer view; \
	else \
		echo "no display (or CI): skipping the viewer; run ./$(BUILD)/conifer view on a desktop"; \
	fi

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# The suite under AddressSanitizer + UndefinedBehaviorSanitizer.
test-asan: setup
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan

update-golden: build
	CONIFER_UPDATE_GOLDEN=1 ctest --test-dir $(BUILD) -L golden --output-on-failure
	@echo "goldens rewritten in tests/golden/: look at them, then commit"

clean:
	rm -rf $(BUILD) build-asan out
