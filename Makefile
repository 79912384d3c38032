# The two commands for a fresh machine:
#   make demo   installs the missing build packages (only those), builds Release, renders the
#               built-in demo scene and compares the detail techniques on a brick plane
#   make test   installs everything the tests use (test libraries, peers, Slurm, Node.js),
#               builds with the tests and the Python module, runs every test
# Other targets: build, sanitize (address+undefined build running the tests), fuzz (libFuzzer
# targets for FUZZ_SECONDS each, default 60), tsan (ThreadSanitizer build running the render
# and compare tests), bench, format, peers (installs Blender Cycles and Embree's tutorials for
# scripts/peers/).

BUILD ?= build
JOBS ?= $(shell nproc)
DEMO_OUT ?= out/demo.exr
DEMO_COMPARE ?= out/demo-compare

.PHONY: deps deps-test peers configure build demo test sanitize fuzz tsan bench format clean

FUZZ_SECONDS ?= 60

deps:
	@scripts/install-deps.sh build

deps-test:
	@scripts/install-deps.sh test

peers:
	@scripts/install-deps.sh peers

configure: deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	@mkdir -p $(dir $(DEMO_OUT))
	$(BUILD)/tools/relief render scenes/demo.json -o $(DEMO_OUT)
	@echo "demo images: $(DEMO_OUT) (layered EXR) and $(DEMO_OUT:.exr=.png) (preview)"
	$(BUILD)/tools/relief compare scenes/compare/brick_plane.json -o $(DEMO_COMPARE) \
	  --modes none,normal,parallax,pom --elevations 60,30,5
	@echo "demo comparison: $(DEMO_COMPARE)/report.html (open it in a browser)"

test: deps-test
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DRELIEF_BUILD_TESTS=ON \
	  -DRELIEF_BUILD_PYTHON=ON >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)
	@cd $(BUILD) && ctest --output-on-failure --no-tests=error -j 2

sanitize: deps-test
	@cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DRELIEF_SANITIZE=address,undefined >/dev/null
	@cmake --build build-asan -j $(JOBS)
	@cd build-asan && ASAN_OPTIONS=new_delete_type_mismatch=0 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizers/lsan.supp ctest --output-on-failure -j 2

fuzz: deps-test
	@scripts/fuzz.sh $(FUZZ_SECONDS)

# ThreadSanitizer: the render and compare tests with every race reported (scripts/tsan.sh
# builds an instrumented oneTBB from Debian's source package first).
tsan: deps-test
	@scripts/tsan.sh

bench: build
	$(BUILD)/tools/relief bench scenes/demo.json --width 512 --height 512 --spp 16

format:
	@clang-format -i $$(git ls-files '*.cpp' '*.h')

clean:
	rm -rf $(BUILD) build-asan build-fuzz build-tsan out
