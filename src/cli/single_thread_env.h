// Runs the numeric libraries on one thread.
//
// Why: Debian's CHOLMOD opens an OpenMP team of 4 threads (a num_threads clause compiled in)
// for many small loops of every supernodal factorization, and OpenBLAS (pthread build) starts
// one thread per core; on this project's 2-core machines they spin and yield against each
// other. Measured on meshlab_rangemap_lato000 (even layout, 145 factorizations of 88k
// unknowns): 60.6 s with the libraries' defaults, 38.6 s with one thread each. OpenBLAS's
// thread count also changes the rounding of its products, so the output would depend on the
// machine's core count; with one thread it does not.
//
// How: libgomp reads OMP_THREAD_LIMIT and OpenBLAS reads OPENBLAS_NUM_THREADS in their
// constructors, before main() (glibc resets the environment a .preinit_array entry would
// set), and OMP_THREAD_LIMIT has no run-time API: so the CLI sets both and executes itself
// once more (about 20 ms). Values the user set are kept; nothing happens when both are set.
#pragma once

namespace slitmap {

void pinNumericThreads(char** argv);

}  // namespace slitmap
