# lcebeam -- build, run, test, benchmark, plot.
#   make run CASE=bend [ARGS='--set k=v ...']   run data/CASE.scene into out/CASE[-HASH]/
#   make test                                    build and run every Check suite
#   make mutants                                 plant each bug of tests/mutants.txt, fail if one survives
#   make asan test                               the same under ASan + UBSan
#   make regress-full                            full scenes' outputs bit-identical to the record
#   make plot RUN=DIR                            the figures of one run, into DIR
#   make lib | make install PREFIX=DIR | make uninstall | make python   the C library and the Python package
#   make bench | make bench-variants | make bench-scipy | make plots | make docs | make dist | make fuzz FUZZ_SECONDS=600 (each of two parsers)
CC      ?= gcc
PKGS    := lapacke openblas check
# Recursive on purpose: evaluated after `deps` has installed pkg-config on a fresh machine.
PKG_CFLAGS = $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   = $(shell pkg-config --libs lapacke openblas 2>/dev/null)
CHECK_LIBS = $(shell pkg-config --libs check 2>/dev/null)
WARN    := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
           -Wpointer-arith -Wcast-qual -Wundef
OPT     ?= -O2
# One folder per module under src/ (docs/architecture.md); each module's headers beside its
# code, include/ the public API.
MODDIRS := $(sort $(patsubst %/,%,$(dir $(wildcard src/*/*.c src/*/*.h))))
INC     := -Iinclude $(addprefix -I,$(MODDIRS))
HDRS    := $(wildcard include/*.h src/*/*.h)
# Every object position-independent (one object set for the program, the tests, the
# static and the shared library; -fvisibility=hidden: the shared library exports only
# the lcebeam_* of include/lcebeam.h, and calls inside it bind locally, as before).
PIC     := -fPIC -fvisibility=hidden
CFLAGS_ALL = -std=c11 -D_POSIX_C_SOURCE=200809L $(OPT) -g $(WARN) $(PIC) $(INC) $(PKG_CFLAGS) $(SAN)
LDLIBS_ALL = $(PKG_LIBS) -lm $(SAN)

BUILD   := build
ifneq ($(filter asan,$(MAKECMDGOALS)),)
  SAN   := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all \
           -DLCE_CHECKS
  BUILD := build-asan
endif

# src/cli/ is the program (it prints and exits); the rest is the library
MAINSRC  := $(wildcard src/cli/*.c)
SRC      := $(filter-out $(MAINSRC),$(wildcard src/*/*.c))
SCENES   := $(sort $(wildcard data/*.scene))
GEN      := $(BUILD)/gen/scenes.c $(BUILD)/gen/version.c
OBJ      := $(SRC:src/%.c=$(BUILD)/obj/%.o) $(GEN:$(BUILD)/gen/%.c=$(BUILD)/obj/gen_%.o)
LIB      := $(BUILD)/liblce.a
BIN      := bin/lcebeam
ifneq ($(BUILD),build)
  BIN    := $(BUILD)/bin/lcebeam
endif
TESTSRC  := $(wildcard tests/test_*.c)
TESTBIN  := $(TESTSRC:tests/%.c=$(BUILD)/tests/%)
TESTUTIL := $(wildcard tests/util_*.c)

CASE    ?= bend
ARGS    ?=
VERSION := $(shell cat VERSION)
MAJOR   := $(firstword $(subst ., ,$(VERSION)))
# The library (include/lcebeam.h; docs/api.md): liblcebeam.so.MAJOR (soname) ->
# liblcebeam.so.VERSION, and liblcebeam.a (the same objects as liblce.a).
SONAME  := liblcebeam.so.$(MAJOR)
SOLIB   := $(BUILD)/liblcebeam.so.$(VERSION)
ALIB    := $(BUILD)/liblcebeam.a
PREFIX  ?= /usr/local
DESTDIR ?=
PYTHON  ?= /usr/bin/python3

.PHONY: all deps deps-plots deps-sweep deps-bench deps-python lib install uninstall example python pytest run test asan bench bench-variants bench-scipy plots plot check-figures docs dist fuzz clean regress-full regress-update mutants tests slurm-local slurm-local-stop FORCE
all: $(BIN) lib

# Install what a fresh Debian lacks: .ci/deps.sh asks dpkg-query for each package and,
# as root, runs apt-get update && apt-get install for the missing ones; otherwise it
# prints that exact apt-get line and fails.
deps:
	@./.ci/deps.sh liblapacke-dev libopenblas-dev check pkg-config

# The Python package (python/, docs/python.md): Debian's Python with NumPy and pytest.
deps-python:
	@./.ci/deps.sh python3-dev python3-numpy python3-setuptools python3-wheel python3-pytest python3-pip

deps-plots:
	@./.ci/deps.sh gnuplot-nox

deps-bench:
	@./.ci/deps.sh python3-numpy python3-scipy

# The sweep engines' test (tests/test_engines.c) runs GNU parallel and a real single-node
# Slurm (tests/slurm-cluster.sh starts and stops it).
deps-sweep:
	@./.ci/deps.sh parallel slurm-wlm munge

# A single-node Slurm on this machine to try `sweep --engine slurm` (root; the same
# cluster test_engines starts: docs/sweep.md).  Everything lives in SLURM_DIR.
SLURM_DIR ?= /tmp/lcebeam-slurm
slurm-local: | deps-sweep
	@mkdir -p $(SLURM_DIR) && tests/slurm-cluster.sh start $(SLURM_DIR) >/dev/null && \
	  echo "slurm-local: a one-node Slurm is up (partition test, $$(nproc) CPUs); in each shell that uses it:" && \
	  echo "  export SLURM_CONF=$(SLURM_DIR)/slurm.conf" && \
	  echo "slurm-local: stop it with: make slurm-local-stop (tests/slurm-cluster.sh stop $(SLURM_DIR))"

slurm-local-stop:
	@tests/slurm-cluster.sh stop $(SLURM_DIR) && echo "slurm-local: stopped ($(SLURM_DIR) kept: its logs)"

$(BUILD)/obj/%.o: src/%.c $(HDRS) | deps
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

# The shipped scenes, embedded so that `lcebeam keys` names their values wherever it runs.
$(BUILD)/gen/scenes.c: $(SCENES) Makefile
	@mkdir -p $(@D)
	@{ echo '/* generated by the Makefile from the scene files in data/: do not edit */'; \
	  echo '#include "keyref.h"'; echo 'const lce_scene_src lce_scenes[] = {'; \
	  for f in $(SCENES); do \
	    printf '    {"%s", "%s",\n' "$$(basename $$f .scene)" "$$f"; \
	    sed -e 's/\\/\\\\/g' -e 's/"/\\"/g' -e 's/^/     "/' -e 's/$$/\\n"/' $$f; echo '    },'; \
	  done; echo '};'; echo 'const int lce_nscenes = $(words $(SCENES));'; } > $@.tmp && mv $@.tmp $@

# VERSION is the one place of the version; the build bakes in `git describe` of this
# checkout (not of a repository around an unpacked tarball), else .tarball-version.
DESCRIBE = $(shell if [ "$$(git rev-parse --show-toplevel 2>/dev/null)" = "$(CURDIR)" ]; then \
             git describe --always --dirty --tags 2>/dev/null; \
           elif [ -f .tarball-version ]; then cat .tarball-version; else echo unknown; fi)
$(BUILD)/gen/version.c: VERSION FORCE
	@mkdir -p $(@D)
	@printf '/* generated by the Makefile: do not edit */\nconst char lce_version[] = "%s";\nconst char lce_build[] = "%s";\n' \
	  '$(VERSION)' '$(DESCRIBE)' > $@.tmp
	@if cmp -s $@.tmp $@; then rm $@.tmp; else mv $@.tmp $@; fi

$(BUILD)/obj/gen_%.o: $(BUILD)/gen/%.c $(HDRS) | deps
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(LIB): $(OBJ)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

lib: $(BUILD)/$(SONAME) $(ALIB)

$(SOLIB): $(OBJ)
	@mkdir -p $(@D)
	$(CC) -shared -Wl,-soname,$(SONAME) -Wl,--no-undefined -o $@ $^ $(LDLIBS_ALL)

$(BUILD)/$(SONAME): $(SOLIB)
	ln -sf $(notdir $(SOLIB)) $@
	ln -sf $(SONAME) $(BUILD)/liblcebeam.so

$(ALIB): $(LIB)
	cp $(LIB) $@

$(BUILD)/lcebeam.pc: lcebeam.pc.in VERSION
	@mkdir -p $(@D)
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(VERSION)|' lcebeam.pc.in > $@

# make install PREFIX=DIR [DESTDIR=STAGE]: the header, both libraries, lcebeam.pc, the
# program; make uninstall removes exactly those.
install: $(BIN) lib FORCE
	@rm -f $(BUILD)/lcebeam.pc && $(MAKE) --no-print-directory $(BUILD)/lcebeam.pc PREFIX='$(PREFIX)'
	install -d '$(DESTDIR)$(PREFIX)/include' '$(DESTDIR)$(PREFIX)/lib/pkgconfig' '$(DESTDIR)$(PREFIX)/bin'
	install -m 644 include/lcebeam.h '$(DESTDIR)$(PREFIX)/include/'
	install -m 755 $(SOLIB) '$(DESTDIR)$(PREFIX)/lib/'
	ln -sf $(notdir $(SOLIB)) '$(DESTDIR)$(PREFIX)/lib/$(SONAME)'
	ln -sf $(SONAME) '$(DESTDIR)$(PREFIX)/lib/liblcebeam.so'
	install -m 644 $(ALIB) '$(DESTDIR)$(PREFIX)/lib/'
	install -m 644 $(BUILD)/lcebeam.pc '$(DESTDIR)$(PREFIX)/lib/pkgconfig/'
	install -m 755 $(BIN) '$(DESTDIR)$(PREFIX)/bin/'

uninstall:
	rm -f '$(DESTDIR)$(PREFIX)/include/lcebeam.h' '$(DESTDIR)$(PREFIX)/lib/$(notdir $(SOLIB))' \
	  '$(DESTDIR)$(PREFIX)/lib/$(SONAME)' '$(DESTDIR)$(PREFIX)/lib/liblcebeam.so' \
	  '$(DESTDIR)$(PREFIX)/lib/liblcebeam.a' '$(DESTDIR)$(PREFIX)/lib/pkgconfig/lcebeam.pc' \
	  '$(DESTDIR)$(PREFIX)/bin/lcebeam'

# examples/tip.c built against a temporary install with pkg-config, run, its output
# checked against the command line's history.tsv (tests/example.sh).
example: $(BIN) lib
	@./tests/example.sh '$(abspath $(BUILD))/example' $(BIN)

# The Python package: make python installs it (pip, Debian's Python, no index);
# make pytest runs its tests against this build's shared library (python/ on PYTHONPATH).
python: lib | deps-python
	cp $(SOLIB) python/lcebeam/$(SONAME)
	$(PYTHON) -m pip install --no-build-isolation --no-index --break-system-packages ./python

pytest: $(BIN) lib | deps-python
	@LCEBEAM_LIB='$(abspath $(BUILD)/$(SONAME))' LCE_BIN='$(abspath $(BIN))' ./tests/pytest.sh $(PYTHON)

$(BIN): $(MAINSRC) $(LIB) $(HDRS) | deps
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) $(MAINSRC) $(LIB) $(LDLIBS_ALL) -o $@

$(BUILD)/tests/%: tests/%.c $(TESTUTIL) $(wildcard tests/*.h) $(HDRS) $(LIB) | deps
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests $< $(TESTUTIL) $(LIB) $(CHECK_LIBS) $(LDLIBS_ALL) -o $@

# out/CASE for the scene as it is, out/CASE-HASH with ARGS='--set ...' (the program
# prints it); a re-run replaces the earlier one once it completes.  OUT=DIR: there.
run: $(BIN)
	$(BIN) run data/$(CASE).scene --force $(if $(OUT),--out $(OUT)) $(ARGS)

# test_output (every failure path of the writers) again under valgrind, when installed
# (not under ASan, whose runtime valgrind cannot host).
VALGRIND = $(if $(SAN),,$(shell command -v valgrind 2>/dev/null))
tests: $(BIN) $(TESTBIN)

# Without SAN: the example against a temporary install and the Python tests first (a
# failure stops make test; pytest's own line says skips, and tests/pytest.sh fails on any
# skip), then every Check suite; the last line is tests/run.sh's "N passed, N failed".
test: $(BIN) $(TESTBIN) $(if $(SAN),,lib) | deps-sweep $(if $(SAN),,deps-python)
	@if [ -z "$(SAN)" ]; then $(MAKE) --no-print-directory example && \
	  LCEBEAM_LIB='$(abspath $(BUILD)/$(SONAME))' LCE_BIN='$(abspath $(BIN))' ./tests/pytest.sh $(PYTHON); fi
	@LCE_BIN=$(BIN) ./tests/run.sh $(TESTBIN)
	@if [ -n "$(VALGRIND)" ]; then \
	  CK_FORK=no valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=all \
	    $(BUILD)/tests/test_output >$(BUILD)/tests/test_output.valgrind 2>&1 \
	  && echo "valgrind: test_output clean" \
	  || { cat $(BUILD)/tests/test_output.valgrind; echo "valgrind: test_output FAILED"; exit 1; }; fi

# Plant each bug of tests/mutants.txt in a scratch copy and run the suites (tests/mutants.sh):
# fails if any survives.  MUTANTS='name ...' runs only those.
mutants:
	@./tests/mutants.sh -j 2 $(MUTANTS)

asan: $(BIN) $(TESTBIN)

# The full-length scenes' outputs against tests/regress.sha256 (test_regress checks the
# short ones on every make test); -update rewrites it (a commit that changes outputs).
regress-full: $(BIN)
	@./tests/regress.sh $(BIN) check

regress-update: $(BIN)
	@./tests/regress.sh $(BIN) update

# Speed against error against the full model (docs/bench.md; not part of make test: a few
# minutes, BENCH_REPS=1 for a quick pass).  bench-variants: issue 11's variants, each
# against its own full-model reference (cached in out/bench_ref/ until src/ changes).
bench: $(BIN)
	OPENBLAS_NUM_THREADS=1 ./plots/bench.sh $(BIN)

bench-variants: $(BIN)
	OPENBLAS_NUM_THREADS=1 ./plots/bench_variants.sh $(BIN) $(VARIANT_SCENES)

# The bend scene solved independently with SciPy (plots/scipy_bend.py) against the full
# model, and the two timed side by side (data/bench_scipy.md; ~2 min; installs nothing:
# make deps-bench).  PYTHON is Debian's, where deps-bench puts NumPy and SciPy.
bench-scipy: $(BIN)
	OPENBLAS_NUM_THREADS=1 ./plots/bench_scipy.sh $(BIN) $(PYTHON)

# The paper's figures from fresh default runs in $(BUILD)/paper (never from out/).
plots: $(BIN) | deps-plots
	./plots/make_plots.sh $(BIN) $(BUILD)/paper

# The committed figures are what the code makes: the runs of make_plots.sh redone in
# $(BUILD)/check-figures, their tables against plots/figures.sha256 (written by make plots
# with the figures) and the headline table against data/headline.md (~40 s of CPU: run by
# .ci/run, not by make test).  No gnuplot needed: PNG bytes are not compared.
check-figures: $(BIN)
	OPENBLAS_NUM_THREADS=1 ./plots/check_figures.sh $(BIN) $(BUILD)/check-figures

# The figures that fit one run folder, into it: make plot RUN=out/bend
plot: | deps-plots
	@test -n "$(RUN)" || { echo "usage: make plot RUN=DIR" >&2; exit 2; }
	./plots/plot_run.sh $(RUN)

# docs/keys.md from the key table (test_cli fails when the committed file differs).
docs: $(BIN)
	$(BIN) keys --markdown > docs/keys.md.tmp && mv docs/keys.md.tmp docs/keys.md

# A source tarball that knows its version without .git.
dist:
	@mkdir -p $(BUILD)
	echo '$(DESCRIBE)' > $(BUILD)/.tarball-version
	git archive --prefix=lcebeam-$(VERSION)/ --add-file=$(BUILD)/.tarball-version -o lcebeam-$(VERSION).tar.gz HEAD
	@echo lcebeam-$(VERSION).tar.gz

FUZZ_SECONDS ?= 60
FUZZ_CC := clang -std=c11 -D_POSIX_C_SOURCE=200809L -g -O1 $(INC) -fsanitize=fuzzer,address,undefined
# Two targets, FUZZ_SECONDS each: the scene parser and the sweep spec parser.  New inputs
# go to the first (scratch) directory; tests/corpus* (minimised, committed) and data/
# only seed it.
fuzz: | deps
	@mkdir -p $(BUILD)/fuzz/corpus $(BUILD)/fuzz/corpus_sweep
	$(FUZZ_CC) tests/fuzz_params.c src/io/params.c src/base/lce_warn.c src/base/lce_alloc.c -lm -o $(BUILD)/fuzz/fuzz_params
	$(FUZZ_CC) tests/fuzz_sweep.c src/sweep/sweep_spec.c src/io/params.c src/stages/mesh.c src/base/lce_warn.c src/base/lce_alloc.c -lm \
	  -o $(BUILD)/fuzz/fuzz_sweep
	$(BUILD)/fuzz/fuzz_params -max_total_time=$(FUZZ_SECONDS) -max_len=4096 $(BUILD)/fuzz/corpus tests/corpus data
	$(BUILD)/fuzz/fuzz_sweep -max_total_time=$(FUZZ_SECONDS) -max_len=4096 $(BUILD)/fuzz/corpus_sweep tests/corpus_sweep

clean:
	rm -rf build build-asan bin out
