# SPDX-License-Identifier: Apache-2.0
# The three commands a newcomer needs (see README.md):
#   make setup   install everything on a fresh Debian machine and build
#   make demo    the main job: the firmware drives a simulated XL430 pair
#   make test    every test: C (ctest: host+sanitizers, QEMU boot, fuzz) and Python (pytest)
SHELL := /bin/bash
PY     ?= python3
VENV   := .venv
VPY    := $(VENV)/bin/python
JOBS   ?= 2
SUDO   := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

DEBIAN_PACKAGES := gcc-arm-none-eabi libnewlib-arm-none-eabi cmake libcmocka-dev \
	qemu-system-arm cppcheck clang libclang-rt-14-dev clang-format python3-venv make

.PHONY: setup setup-debian setup-python build demo test test-c test-python lint gen-check bench clean

setup: setup-debian setup-python build

setup-debian:
	$(SUDO) apt-get update -qq
	DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $(DEBIAN_PACKAGES)

setup-python:
	[ -x $(VPY) ] || $(PY) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip
	$(VPY) -m pip install -q -c host/constraints.txt -e 'host[dev]' -e hil_sim

# build/host: unit tests under ASan+UBSan. build/host-lib: the lockstep
# library hil_sim loads (no sanitizers: it is dlopen'ed by Python).
# build/stm32: the real image. build/fuzz: libFuzzer targets (clang).
build:
	cmake -S firmware -B build/host -DTFG_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug >/dev/null
	cmake --build build/host -j$(JOBS)
	cmake -S firmware -B build/host-lib -DCMAKE_BUILD_TYPE=Release >/dev/null
	cmake --build build/host-lib -j$(JOBS)
	cmake -S firmware -B build/stm32 -DCMAKE_TOOLCHAIN_FILE=$(CURDIR)/firmware/ports/stm32f405/toolchain.cmake >/dev/null
	cmake --build build/stm32 -j$(JOBS)
	CC=clang cmake -S firmware -B build/fuzz -DTFG_FUZZ=ON >/dev/null
	cmake --build build/fuzz -j$(JOBS)

demo:
	$(VENV)/bin/tfg sim pick --object tomato --png out/pick_tomato.png

test: build lint test-c test-python

test-c:
	ctest --test-dir build/host --output-on-failure -j$(JOBS)
	ctest --test-dir build/stm32 --output-on-failure
	ctest --test-dir build/fuzz --output-on-failure -R fuzz

# Both tiers: a plain `pytest` leaves out the tests marked slow (pytest.ini).
test-python:
	$(VENV)/bin/pytest -q -m "slow or not slow" host/tests hil_sim/tests tests

# Every generated file against its generator: exit 1 names the stale file and the command.
gen-check:
	$(VPY) firmware/tools/gen_control_table.py --check
	$(VPY) firmware/tools/gen_link.py --check
	$(VPY) firmware/tools/gen_fw_structs.py --check

lint: gen-check
	$(VENV)/bin/ruff check host hil_sim tests firmware/tools
	cppcheck --quiet --error-exitcode=1 --std=c11 --enable=warning,performance,portability \
		--inline-suppr -I firmware/core -I firmware/hal firmware/core firmware/app firmware/ports
	firmware/tools/check_format.sh

bench:
	$(VENV)/bin/tfg bench bus

clean:
	rm -rf build
