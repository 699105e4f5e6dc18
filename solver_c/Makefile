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

.PHONY: all test test-plain test-asan valgrind lib clean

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

$(BUILD):
	mkdir -p $(BUILD)

test: test-plain test-asan

test-plain: $(BUILD)/test_solver
	./$(BUILD)/test_solver

test-asan: $(BUILD)/test_solver_asan
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 ./$(BUILD)/test_solver_asan

valgrind: $(BUILD)/test_solver
	valgrind --error-exitcode=1 --leak-check=full -q ./$(BUILD)/test_solver

clean:
	rm -rf $(BUILD)
