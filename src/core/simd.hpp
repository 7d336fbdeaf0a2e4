// The one way the engine compiles code for wider vectors, and the one question of what the
// processor runs. Physics code calls its kernels; only this header and the vector files say
// how they are sped up.
//
// - A loop the compiler vectorises: TRIBO_VECTOR_CLONES before its function. GCC compiles it for
//   AVX-512, for AVX2 and for the baseline, and the loader picks the widest the processor runs.
//   Clang 14 (Debian 12's, the fuzzers' compiler) keeps one body of such a function, compiled for
//   the first target, under its plain name: its builds died of an illegal instruction on a
//   processor without AVX-512. It gets the baseline alone.
// - Hand-written vector code: in a file of its own beside the one-lane reference it must match
//   (name.cpp holds the reference and the choice, name_avx2.cpp and name_avx512.cpp the vectors),
//   each function marked TRIBO_TARGET_AVX2 or TRIBO_TARGET_AVX512, and called only where
//   best_isa() says the processor runs it.
//   Attributes rather than -mavx2 on those files: an inline function (std::max, a helper shared with
//   the reference) that a file compiled with -mavx2 keeps out of line is a weak symbol, which the
//   linker may take for the generic code too, and that dies on an older processor. With attributes
//   the rest of the file stays generic, and a helper becomes AVX2 code only where it is inlined
//   into a marked function.
//
// Every path gives the same bits: the build contracts no multiply-adds (-ffp-contract=off), each
// lane of a vector does the reference's operations in its order, and a fused multiply-add is
// written as one (std::fma in the reference) wherever the vector code uses one.
#pragma once

namespace tribo {

// TRIBO_VECTOR_CLONES_AVX2: the same without the AVX-512 body, for short loops where it measured
// slower than the AVX2 one (the mesh stencils: 1.5 % more time for the whole mesh field).
#if defined(__clang__)
#define TRIBO_VECTOR_CLONES
#define TRIBO_VECTOR_CLONES_AVX2
#else
#define TRIBO_VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#define TRIBO_VECTOR_CLONES_AVX2 __attribute__((target_clones("avx2", "default")))
#endif
#define TRIBO_TARGET_AVX2 __attribute__((target("avx2,fma")))
#define TRIBO_TARGET_AVX512 __attribute__((target("avx512f")))

// The instruction sets the hand-written code comes in, narrowest first: a path runs where
// best_isa() is at least its own.
enum class Isa { Scalar, Avx2Fma, Avx512 };

// What this processor runs, asked once.
inline Isa best_isa() {
  static const Isa isa = [] {
    __builtin_cpu_init();
    if (!(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))) return Isa::Scalar;
    return __builtin_cpu_supports("avx512f") ? Isa::Avx512 : Isa::Avx2Fma;
  }();
  return isa;
}

// The widest path at most `limit` (a test's or benchmark's choice) that the processor runs.
inline Isa isa_up_to(Isa limit) { return best_isa() < limit ? best_isa() : limit; }

}  // namespace tribo
