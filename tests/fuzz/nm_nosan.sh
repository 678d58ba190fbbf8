#!/bin/sh
# nm without the sanitizers' own symbols, for tests/check_symbols.sh under
# `make sanitize` (the Makefile passes NM=.../nm_nosan.sh): an instrumented
# object also calls __asan_*, __ubsan_*, __sanitizer_* and friends, which are
# the runtime's, not calls of grotto's code. Every other symbol passes
# through, so the libm and outside-function checks still apply.
out=$(${REAL_NM:-nm} "$@") || exit $?
printf '%s\n' "$out" | grep -v -E '(^|[[:space:]])_*(asan|ubsan|lsan|sanitizer)[_.]|__(start|stop)_asan_globals' || true
