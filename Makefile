# conifer — the user's entry point. `make demo` and `make test` do all the set-up.
BUILD ?= build
PRESET_FLAGS ?= -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
JOBS ?= $(shell nproc)

.PHONY: setup check-programs configure build demo test test-asan update-golden bench fuzz fuzz-build fuzz-smoke clean

setup:
	@./scripts/setup.sh

# Fails when a test, this Makefile, .ci/run or a script calls a program whose Debian package
# setup does not install (scripts/packages.txt); CI runs it before `make test`.
check-programs: setup
	@python3 scripts/check_programs.py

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

# libFuzzer on the parsers (tests/fuzz/, docs/robustness.md), in build-fuzz/ with clang, ASan
# and UBSan. Each target runs FUZZ_SECONDS; new inputs go to build-fuzz/corpus/<target>/, a
# crash, leak, timeout or OOM to build-fuzz/artifacts/<target>/ (then keep it in
# tests/fuzz/regressions/<target>/, where the normal build's ctest replays it).
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := scene grammar derive module_string turtle
FUZZ_FLAGS ?= -timeout=10 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1

fuzz-build:
	@CONIFER_SETUP_FUZZ=1 ./scripts/setup.sh
	@if [ ! -f $(FUZZ_BUILD)/build.ninja ]; then \
		CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
			-DCONIFER_FUZZ=ON -DCONIFER_BUILD_BENCH=OFF \
			"-DCONIFER_ONLY_MODULES=core;scene;terrain;lsystem;forest" -DCONIFER_ONLY_TESTS=fuzz; \
	fi
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZ_TARGETS))

fuzz: fuzz-build
	@set -e; for t in $(FUZZ_TARGETS); do \
		mkdir -p $(FUZZ_BUILD)/corpus/$$t $(FUZZ_BUILD)/artifacts/$$t tests/fuzz/regressions/$$t; \
		dict=""; [ -f tests/fuzz/$$t.dict ] && dict="-dict=tests/fuzz/$$t.dict"; \
		case $$t in derive|module_string|turtle) dict="-dict=tests/fuzz/grammar.dict";; esac; \
		echo "fuzz: $$t for $(FUZZ_SECONDS) s"; \
		./$(FUZZ_BUILD)/tests/fuzz/fuzz_$$t $(FUZZ_FLAGS) $$dict -max_total_time=$(FUZZ_SECONDS) \
			-artifact_prefix=$(FUZZ_BUILD)/artifacts/$$t/ \
			$(FUZZ_BUILD)/corpus/$$t tests/fuzz/corpus/$$t tests/fuzz/regressions/$$t \
			> $(FUZZ_BUILD)/fuzz_$$t.log 2>&1 \
			|| { tail -40 $(FUZZ_BUILD)/fuzz_$$t.log; echo "fuzz: $$t found a bug (see $(FUZZ_BUILD)/artifacts/$$t/)"; exit 1; }; \
		grep -E "stat::number_of_executed_units|Done [0-9]+ runs" $(FUZZ_BUILD)/fuzz_$$t.log | tail -1; \
	done

# What CI runs: every target for 15 s.
fuzz-smoke:
	@$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=15

update-golden: build
	CONIFER_UPDATE_GOLDEN=1 ctest --test-dir $(BUILD) -L golden --output-on-failure
	@echo "goldens rewritten in tests/golden/: look at them, then commit"

clean:
	rm -rf $(BUILD) build-asan $(FUZZ_BUILD) out
