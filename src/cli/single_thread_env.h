// Runs CHOLMOD's OpenMP regions on the calling thread (linked into each executable).
//
// Why: Debian's CHOLMOD 3 opens an OpenMP parallel region (a num_threads(4) clause compiled
// in) for many small loops of every supernode of every factorization. Each region costs
// libgomp a team start and futex system calls, expensive on this project's 2-core VMs
// (measured: 4.9 million futex calls in one even layout of a 250k-triangle sheet, a quarter
// of its time in the kernel and libgomp), and with OMP_THREAD_LIMIT=1 too. "Threads bring
// nothing on 2 cores" (../shared/DEPS.md); on more cores the loops are memory-bound
// scatters. OpenBLAS is set to one thread in sparse_solver.cpp for the same reason and so
// that the rounding of its products does not depend on the core count.
//
// How: this definition of libgomp's entry point GOMP_parallel (GCC's ABI since 4.9:
// GOMP_parallel(fn, data, num_threads, flags) runs fn(data) on a team) comes first in the
// dynamic symbol lookup (the executable precedes its libraries), so CHOLMOD's regions run
// fn(data) once on the calling thread; the outlined loops then see omp_get_num_threads() ==
// 1 and omp_get_thread_num() == 0 and cover their whole range, which is what OpenMP
// defines for a team of one. CHOLMOD imports only GOMP_parallel, omp_get_num_threads and
// omp_get_thread_num (nm -D libcholmod.so.3), so no other libgomp entry is needed.
#pragma once
