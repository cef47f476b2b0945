#!/usr/bin/env bash
# DDEM dynamics (issue 11): energy drift, pulse attenuation and cost of the strain schemes.
#
# Reproduces: the equilibrated scheme's leapfrog-invariant drift over 1e5 steps (linear regime,
#   hex cell, kn/Ep 5, nu_p 0.45 and 0.5), block_jacobi's energy loss on the same start; the
#   amplitude of a shear pulse between 8 and 28 mm of a hex strip (kt/kn 0, kn/Ep 1, nu_p 0.3)
#   per mm at safety 0.8 (equilibrated, block_jacobi) and 0.2 (block_jacobi); the seed strip
#   case (kt/kn 0, kn/Ep 5, nu_p 0.45) bounded at 0.8 of the coupled dt_cr with block_jacobi; and
#   the cost per step of equilibrated against block_jacobi on the seed sample.
# Run:    bash studies/ddem-dynamics/run.sh   (after bash scripts/setup.sh build; a few minutes)
# Writes: nothing; the figures are the test cases' warnings on stdout (tests/solve/
#         test_ddem_dynamics.cpp and test_coupled_critical_dt.cpp state their setups).
set -euo pipefail
cd "$(dirname "$0")/../.."
./build/tests/test_solve "equilibrated DDEM conserves the leapfrog invariant over 1e5 steps, block_jacobi dissipates"
./build/tests/test_solve "DDEM shear pulse on a hex strip: equilibrated keeps its amplitude, block_jacobi attenuates"
./build/tests/test_solve "seed strip, DDEM kt/kn 0, kn/Ep 5, nu_p 0.45, block_jacobi: bounded at 0.8 dt_cr"
./build/tests/test_solve "[bench]"
