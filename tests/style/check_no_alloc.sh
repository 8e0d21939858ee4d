#!/bin/sh
# check_no_alloc.sh SRC: the per-strike path of the core (model, tree,
# kinematics, mass matrix, factorization, indicators, sweep) allocates nothing.
cd "$1/core/src" || exit 2
hits=$(grep -nE '(malloc|calloc|realloc|strdup|alloca)[[:space:]]*\(' \
       linalg.c model.c tree.c kinematics.c inertia.c sole.c indicators.c sweep.c evaluate.c \
       posture.c reference.c)
if [ -n "$hits" ]; then
  echo "allocation in the per-strike path:"; echo "$hits"; exit 1
fi
echo "no allocation in the per-strike path"
