# Front door of indoorfuse. Each target installs the Debian packages it needs first.
#   make demo   - build and run the default scenario end to end
#   make test   - build and run every test (host, both precisions, CLI, MCU link check)
#   make build  - build only
#   make serve-demo - a Mosquitto broker, indoorfuse serve and a replayed walk (under a minute)
#   make bench-deps - also install libmrpt-dev (about 450 packages), for bench speed's MRPT comparison
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CLI := build/bin/indoorfuse

.PHONY: deps bench-deps bench-speed build demo serve-demo test test-sanitize test-tsan mcu mcu-qemu device-report bench format clean

deps:
	@./scripts/install-deps.sh

bench-deps:
	@./scripts/install-deps.sh --bench

build: deps
	cmake --preset release
	cmake --build --preset release -j $(JOBS)

demo: build
	./$(CLI) demo

serve-demo: build
	./scripts/serve-demo.sh

mcu: deps
	cmake --preset mcu-cortex-m4
	cmake --build --preset mcu-cortex-m4 -j $(JOBS)

mcu-qemu: deps
	cmake --preset mcu-cortex-m4-qemu
	cmake --build --preset mcu-cortex-m4-qemu -j $(JOBS)
	ctest --preset mcu-cortex-m4-qemu

device-report: deps
	@cmake --preset mcu-cortex-m4-qemu > /dev/null
	@cmake --build --preset mcu-cortex-m4-qemu -j $(JOBS) > /dev/null
	@./scripts/device-report.sh build-qemu/bin/indoorfuse_device_tests.elf

test: build mcu mcu-qemu
	ctest --preset release -j $(JOBS)

test-sanitize: deps
	cmake --preset debug-sanitize
	cmake --build --preset debug-sanitize -j $(JOBS)
	ctest --preset debug-sanitize -j $(JOBS)

test-tsan: deps
	cmake --preset tsan
	cmake --build --preset tsan -j $(JOBS)
	ctest --preset tsan -j $(JOBS)

bench: build
	./build/bin/indoorfuse_bench --benchmark_min_time=0.2

# The CLI's speed benchmark with MRPT's CParticleFilter beside it (as shipped and with the same
# numerics): installs libmrpt-dev, reconfigures so that CMake finds it, builds, runs.
bench-speed: bench-deps build
	./$(CLI) bench speed

format:
	find core host apps tests bench firmware -name '*.cpp' -o -name '*.hpp' | xargs clang-format -i

clean:
	rm -rf build build-sanitize build-tsan build-mcu build-qemu
