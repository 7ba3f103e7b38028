# The sanitizers' runtime options for every sanitizer-built process (sourced by
# scripts/test_sanitizers.sh and bench/fuzz_long.sh, so CI and long fuzzing campaigns judge
# alike). Any report ends its process (halt_on_error), so a test or fuzz run fails.
# LeakSanitizer is on: a leak at exit fails the process like any other report. (It was off
# until session 9: OpenNI2's drivers, unloaded at shutdown, left allocations whose stacks
# LSan could not name. OpenNI2 is now never shut down, so tests/sanitizers/lsan.supp can
# name its libraries.)
sanitizer_supp="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tests/sanitizers"
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:detect_stack_use_after_return=0:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$sanitizer_supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$sanitizer_supp/ubsan.supp"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$sanitizer_supp/tsan.supp"
