# The IvP solver library and its C tests. `make test` builds and runs the tests twice: an
# optimised build, then an AddressSanitizer + UndefinedBehaviorSanitizer build. `make
# valgrind` runs the optimised test binary under valgrind when it is installed.
CC ?= cc
CSTD = -std=c11 -Wall -Wextra -Werror -pedantic
OPT = -O2
SAN = -O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
BUILD = build
SRC = src/ivp_solver.c
HDR = include/ivp_solver.h
TESTS = tests/test_solver.c

.PHONY: all test test-plain test-asan test-problems valgrind lib clean

all: lib

lib: $(BUILD)/libivpsolver.a

$(BUILD)/ivp_solver.o: $(SRC) $(HDR) | $(BUILD)
	$(CC) $(CSTD) $(OPT) -Iinclude -c $(SRC) -o $@

$(BUILD)/libivpsolver.a: $(BUILD)/ivp_solver.o
	$(AR) rcs $@ $^

$(BUILD)/test_solver: $(TESTS) $(SRC) $(HDR) | $(BUILD)
	$(CC) $(CSTD) $(OPT) -Iinclude $(TESTS) $(SRC) -lm -o $@

$(BUILD)/test_solver_asan: $(TESTS) $(SRC) $(HDR) | $(BUILD)
	$(CC) $(CSTD) $(SAN) -Iinclude $(TESTS) $(SRC) -lm -o $@

$(BUILD)/run_problems: tests/run_problems.c $(SRC) $(HDR) | $(BUILD)
	$(CC) $(CSTD) $(OPT) -D_POSIX_C_SOURCE=199309L -Iinclude tests/run_problems.c $(SRC) -lm -o $@

$(BUILD)/run_problems_asan: tests/run_problems.c $(SRC) $(HDR) | $(BUILD)
	$(CC) $(CSTD) $(SAN) -D_POSIX_C_SOURCE=199309L -Iinclude tests/run_problems.c $(SRC) -lm -o $@

$(BUILD):
	mkdir -p $(BUILD)

test: test-plain test-asan

test-plain: $(BUILD)/test_solver
	./$(BUILD)/test_solver

test-asan: $(BUILD)/test_solver_asan
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 ./$(BUILD)/test_solver_asan

# Problems dumped by `python benchmarks/solver.py --dump DIR` (e.g. the shared problem set):
# every method and several seeds, optimised and under ASan/UBSan (and valgrind with VALGRIND=1).
DUMP ?= build/problems
test-problems: $(BUILD)/run_problems $(BUILD)/run_problems_asan
	./$(BUILD)/run_problems $(DUMP)/*.txt
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 ./$(BUILD)/run_problems_asan $(DUMP)/*.txt
	if [ -n "$(VALGRIND)" ]; then valgrind --error-exitcode=1 --leak-check=full -q ./$(BUILD)/run_problems $(DUMP)/*.txt; fi

valgrind: $(BUILD)/test_solver
	valgrind --error-exitcode=1 --leak-check=full -q ./$(BUILD)/test_solver

clean:
	rm -rf $(BUILD)
