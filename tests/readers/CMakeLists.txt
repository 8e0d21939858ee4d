# tests/readers/: the file readers (C3D, TRC, MOT/STO, CSV, dispatch and merge).
sl_unit_tests(LIBS sl_readers sl_core)
