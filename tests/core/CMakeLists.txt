# tests/core/: unit tests of the mechanics and statistics (one ctest per test_*.c).
sl_unit_tests(LIBS sl_core)
