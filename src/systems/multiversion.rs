//! Per-node kernels compiled once per instruction set and chosen at run time, as the force loop
//! is ([`Simd`](super::forces::Simd)): the crate is built for the target's baseline (SSE2 on
//! x86-64), so without this the passes over the nodes would never use wider vectors.

/// Defines `fn name(args) -> ret` whose body is compiled three times (the baseline, AVX2 and
/// AVX-512 F/VL/BW/DQ) and runs on [`Simd::selected`](super::forces::Simd::selected). Every
/// version gives the same bits: the body's IEEE operations are the same on each path (Rust never
/// fuses a multiply and an add, nor reorders floating-point arithmetic), so only the speed
/// differs. Arguments are plain identifiers; a body that is generic calls an `#[inline(always)]`
/// generic function, so that it is compiled into each version.
macro_rules! multiversion {
    (
        $(#[$meta:meta])*
        $vis:vis fn $name:ident($($arg:ident : $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block
    ) => {
        $(#[$meta])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            fn body($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            fn avx2($($arg: $ty),*) $(-> $ret)? {
                body($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
            fn avx512($($arg: $ty),*) $(-> $ret)? {
                body($($arg),*)
            }
            match $crate::systems::forces::Simd::selected() {
                // SAFETY: `Simd::selected` returns only a path this CPU runs, the one
                // precondition of calling a function compiled for its features.
                #[cfg(target_arch = "x86_64")]
                $crate::systems::forces::Simd::Avx512 => unsafe { avx512($($arg),*) },
                // SAFETY: as above.
                #[cfg(target_arch = "x86_64")]
                $crate::systems::forces::Simd::Avx2 => unsafe { avx2($($arg),*) },
                _ => body($($arg),*),
            }
        }
    };
}
