# tests/pipeline/: the trial pipeline (filtering, ... ) and its reference data.
sl_unit_tests(LIBS sl_pipeline sl_readers sl_core)
