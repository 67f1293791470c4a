#!/bin/sh
# Runs every baseline measurement once; the RESULT lines go to stdout.
# usage: sh run_all.sh [quick|full] > results.log     (PYTHON=... picks the interpreter)
# quick takes some 10 minutes of CPU; full adds the 500² Gauss–Seidel run in plain
# Python, stopped by its CPU budget and extrapolated (another 10 minutes).
set -eu
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
PY=${PYTHON:-python3}
cd "$(dirname "$0")"
$PY formation.py check
for n in 6 1000 100000; do
    for impl in numpy numba; do $PY formation.py rhs $n --impl $impl; done
done
for n in 6 1000; do $PY formation.py ivp $n RK45; done
for n in 100 500 1000 2000; do
    $PY laplace.py $n pyamg-rs
    $PY laplace.py $n pyamg-sa
    $PY laplace.py $n sor-rb-numba
    $PY laplace.py $n spsolve --repeat 1
done
$PY laplace.py 100 gs-python --check-error
if [ "${1:-quick}" = full ]; then
    $PY laplace.py 500 gs-python --max-cpu 600
fi
